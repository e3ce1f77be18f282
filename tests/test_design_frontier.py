"""The frontier figures (``docs/learned/offdiag_gentle/design_frontier.py``) draw the
per-insertion p95 peak, over the episodes a policy inserts, with bootstrap 95 % CIs on both axes
— not the all-episode p95 — and the committed tables are what the script writes from the
committed records (``docs/learned/v1/held_out/seed1``; no simulation)."""

from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from pih_gym.evaluation.report import read_results_csv
from pih_gym.experiments.protocol_comparison import compare

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "docs" / "learned" / "offdiag_gentle" / "design_frontier.py"
SET = ROOT / "docs" / "learned" / "v1" / "held_out" / "seed1"


@pytest.fixture(scope="module")
def frontier():
    spec = importlib.util.spec_from_file_location("design_frontier", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclass looks its module up while it is built
    spec.loader.exec_module(module)
    paths = [SET / "baselines/results.csv", SET / "frontier/results.csv",
             SET / "frontier8/results.csv", *sorted(SET.glob("*_residual_*/results.csv"))]
    results = [r for p in paths for r in read_results_csv(p)]
    points = module.frontier_points(results, compare(results, module.REFERENCE))
    return module, results, points


def _inserted_p95(results, policy, peg) -> float:
    peaks = [r.max_force_n for r in results if r.policy == policy and r.peg_mm == peg
             and r.success]
    return float(np.percentile(peaks, 95)) if peaks else math.nan


def test_the_points_are_per_insertion_p95_with_cis_not_the_all_episode_p95(frontier):
    _, results, points = frontier
    assert len(points) == 26  # 13 policies × 2 pegs
    differ = 0
    for p in points:
        mine = _inserted_p95(results, p.row.policy, p.row.peg_mm)
        assert p.peak.point == pytest.approx(mine, abs=1e-9), p.row.policy
        differ += abs(mine - p.row.peak_p95_n) > 5.0  # the all-episode p95 [N]
        for estimate in (p.peak, p.time, p.success):
            if not math.isnan(estimate.low):
                assert estimate.low <= estimate.point + 1e-9 <= estimate.high + 2e-9
        inserted = [r.success for r in results
                    if r.policy == p.row.policy and r.peg_mm == p.row.peg_mm]
        assert p.success.point == pytest.approx(np.mean(inserted))
        assert p.time.point == pytest.approx(1.0 if p.row.policy == "analytic"
                                             else p.row.time_ratio)
    assert differ >= 20  # on these sets the two p95s differ for nearly every policy
    reference = next(p for p in points if p.row.policy == "analytic" and p.row.peg_mm == 20)
    assert math.isnan(reference.time.low)  # no CI for the reference's own time ratio
    assert reference.peak.low < reference.peak.point < reference.peak.high  # 291–552 N


def test_the_figure_draws_those_values_and_their_cis_on_both_axes(frontier):
    module, _, points = frontier
    fig = module.figure(points)
    try:
        for ax in fig.axes:
            peg = int(ax.get_title().split()[0])
            mine = [p for p in points if p.row.peg_mm == peg]
            value = "time" if ax.get_ylabel().startswith("time") else "success"
            drawn = {}
            for c in ax.containers:
                line, _, bars = c.lines
                x, y = float(line.get_xdata()[0]), float(line.get_ydata()[0])
                horizontal = [s for b in bars for s in b.get_segments()
                              if s[0][1] == s[1][1]]
                drawn[round(x, 6)] = (y, horizontal)
            assert len(drawn) == len({round(p.peak.point, 6) for p in mine})
            for p in mine:
                y, horizontal = drawn[round(p.peak.point, 6)]
                assert y == pytest.approx(getattr(p, value).point)
                if not math.isnan(p.peak.low):  # the x bar spans the per-insertion p95's CI
                    assert horizontal and horizontal[0][0][0] == pytest.approx(p.peak.low)
                    assert horizontal[0][1][0] == pytest.approx(p.peak.high)
            reference = next(p for p in mine if p.row.policy == "analytic")
            assert any(line.get_xdata()[0] == reference.peak.point for line in ax.lines)
            assert "per-insertion" in ax.get_xlabel()
    finally:
        from pih_gym.plots import pyplot

        pyplot().close(fig)


def test_the_committed_tables_are_the_scripts(frontier):
    module, _, points = frontier
    text = (ROOT / "docs" / "learned" / "v1" / "frontier_seed1.md").read_text()
    assert text == module.markdown(points)
