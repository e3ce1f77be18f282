"""``pih-gym bench --versions``: v2 and v1 against v0 in one run (figures, not timed assertions)."""

from __future__ import annotations

import json

from pih_gym.bench_versions import format_table, main


def test_quick_versions_benchmark_reports_every_figure(tmp_path):
    out = tmp_path / "versions.json"
    lines: list[str] = []
    result = main(str(out), quick=True, printer=lines.append)
    assert json.loads(out.read_text()) == result
    for peg in ("20", "30"):
        figures = result["pegs"][peg]
        for landing in ("plate", "diagonal"):
            f = figures["env"][landing]
            assert all(f[f"v{v}_agent_steps_per_s"] > 0 for v in (0, 1, 2))
            assert f["v1_over_v0"] == f["v1_agent_steps_per_s"] / f["v0_agent_steps_per_s"]
            assert f["v2_over_v1"] == f["v2_agent_steps_per_s"] / f["v1_agent_steps_per_s"]
        training = figures["training"]
        assert all(training[f"v{v}_training_steps_per_s"] > 0 for v in (0, 1, 2))
        assert training["v2_over_v0"] == (training["v2_training_steps_per_s"]
                                          / training["v0_training_steps_per_s"])
    table = format_table(result)
    assert lines == [table] and table.count("\n") == 2 + 6 - 1
