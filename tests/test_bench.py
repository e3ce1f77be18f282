"""The benchmark's figures exist and are consistent (schema, not speed: that is noisy)."""

from __future__ import annotations

import json

import pytest

from pih_gym.bench import format_table, main, run_benchmark


@pytest.mark.slow  # times the tick for ~20 s
def test_quick_benchmark_reports_every_figure(tmp_path):
    result = run_benchmark(quick=True)
    for key in ("bare_physics_us_per_tick", "tick_us", "ratio"):
        assert set(result[key]) == {"plate", "hole"}
        assert all(v > 0 for v in result[key].values())
    for case in ("plate", "hole"):
        ratio = result["tick_us"][case] / result["bare_physics_us_per_tick"][case]
        assert abs(result["ratio"][case] - ratio) < 1e-9
        assert result["ratio"][case] > 1.0  # a tick includes the physics
    assert set(result["controller_breakdown_us"]) == {
        "kinematics", "wrench_transform", "admittance", "inverse_kinematics", "joint_control"}
    assert result["agent_steps_per_s"] > 0 and result["real_time_factor"] > 0
    for figures in (result["batched"]["1"], result["batched"]["4"],
                    *result["batched_changing_stiffness"].values()):
        assert figures["per_env_tick_us"] > figures["physics_us_per_env_tick"] > 0
        assert figures["replay_matches"]  # the replayed physics is the env's own trajectory
    for name in ("async", "subproc", "independent"):
        assert result["batched"][f"{name}_speedup_2_vs_1"] > 0
    assert "tick_us" in format_table(result)
    json.dumps(result, default=float)


def test_cli_writes_json(tmp_path, monkeypatch):
    import pih_gym.bench as bench

    monkeypatch.setattr(bench, "run_benchmark", lambda quick: {"fake": quick})
    monkeypatch.setattr(bench, "format_table", lambda result: "table")
    out = tmp_path / "bench.json"
    assert main(["--out", str(out), "--quick"]) == 0
    assert json.loads(out.read_text()) == {"fake": True}
    from pih_gym.cli import main as cli_main

    out2 = tmp_path / "cli.json"
    assert cli_main(["bench", "--quick", "--out", str(out2)]) == 0
    assert json.loads(out2.read_text()) == {"fake": True}
