"""The benchmark's figures exist and are consistent (schema, not speed: that is noisy)."""

from __future__ import annotations

import json
import math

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
        # No "ratio > 1": the tick and the bare physics are timed in separate windows, and on a
        # loaded machine the tick's window can come out faster (0.89 seen in CI). Speed is the
        # bench's own printout, not an assertion.
    assert set(result["controller_breakdown_us"]) == {
        "kinematics", "wrench_transform", "admittance", "inverse_kinematics", "joint_control"}
    assert result["agent_steps_per_s"] > 0 and result["real_time_factor"] > 0
    for figures in (result["batched"]["1"], result["batched"]["4"],
                    *result["batched_changing_stiffness"].values()):
        assert figures["per_env_tick_us"] > 0 and figures["physics_us_per_env_tick"] > 0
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


def _positive_finite(value) -> bool:
    return isinstance(value, float | int) and math.isfinite(value) and value > 0


def test_training_benchmark_reports_every_figure_per_layout_and_algo(tmp_path):
    from pih_gym.training.throughput import format_training_table, run_training_benchmark

    result = run_training_benchmark(quick=True, layouts=(("subproc", 2), ("batched", 4, 2)))
    assert set(result["layouts"]) == {"subproc(2)", "batched(4), 2 threads"}
    for key, figures in result["layouts"].items():
        runs = ("ppo", "sac") if key == "subproc(2)" else \
            ("ppo", "sac", "sac_one_update_per_vector_step")
        assert set(runs) <= set(figures) and (key != "subproc(2)" or
                                              "sac_one_update_per_vector_step" not in figures)
        assert figures["learner_threads"] == (1 if key == "subproc(2)" else 2)
        # a window before the first training and one after each
        assert len(figures["env_only_windows_steps_per_s"]) == len(runs) + 1
        assert all(map(_positive_finite, figures["env_only_windows_steps_per_s"]))
        for algo in runs:
            f = figures[algo]
            budget = result["budgets"]["ppo_steps" if algo == "ppo" else "sac_steps"]
            assert f["agent_steps"] >= budget
            for name in ("learn_wall_s", "training_steps_per_s", "env_only_steps_per_s",
                         "learner_s", "learner_s_per_update", "training_over_env_only",
                         "env_step_s", "other_s"):
                assert _positive_finite(f[name]), (key, algo, name, f[name])
            assert abs(f["training_steps_per_s"] - f["agent_steps"] / f["learn_wall_s"]) < 1e-9
            assert 0 < f["learner_fraction"] < 1  # the updates are part of the learn time
            parts = f["learner_s"] + f["env_step_s"] + f["other_s"]
            assert abs(parts - f["learn_wall_s"]) < 1e-9
            assert f["learner_updates"] >= 1
            assert all(map(_positive_finite, f["over_subproc"].values()))
        # every layout's SAC makes the YAML's updates per agent step
        assert figures["sac"]["updates_per_agent_step"] == 0.5
        assert figures["ppo"]["rollout_samples"] == result["budgets"]["rollout_samples"]
    base = result["layouts"]["subproc(2)"]
    assert all(v == 1.0 for algo in ("ppo", "sac") for v in base[algo]["over_subproc"].values())
    # gradient_steps 1 per vector step of 4 envs: 0.25 per agent step
    fewer = result["layouts"]["batched(4), 2 threads"]["sac_one_update_per_vector_step"]
    assert fewer["updates_per_agent_step"] == 0.25 and fewer["learner_updates"] == \
        result["layouts"]["batched(4), 2 threads"]["sac"]["learner_updates"] / 2
    assert "batched(4), 2 threads | sac_one_update_per_vector_step" in \
        format_training_table(result)
    json.dumps(result)


def test_a_layout_that_fails_in_its_fresh_process_raises_with_its_traceback():
    from pih_gym.training.throughput import measure_layout_alone

    with pytest.raises(RuntimeError, match=r"(?s)measuring nowhere\(2\) failed.*"
                                           r"layout must be one of"):
        measure_layout_alone("nowhere", 2, window_steps=8, ppo_steps=8, sac_steps=8,
                             rollout_samples=8, learning_starts=4, quick=True)


def test_cli_training_flag_runs_the_training_benchmark(tmp_path, monkeypatch):
    import pih_gym.bench as bench
    import pih_gym.training.throughput as throughput

    monkeypatch.setattr(bench, "run_benchmark", lambda quick: pytest.fail("tick bench ran"))
    monkeypatch.setattr(throughput, "run_training_benchmark", lambda quick: {"training": quick})
    monkeypatch.setattr(throughput, "format_training_table", lambda result: "table")
    from pih_gym.cli import main as cli_main

    out = tmp_path / "training.json"
    assert cli_main(["bench", "--training", "--quick", "--out", str(out)]) == 0
    assert json.loads(out.read_text()) == {"training": True}
