"""The readings of v2 as committed: the fit and the held-out prediction are what
``docs/fidelity/readings_map.py`` computes from the committed calibration cells by the rules of
``docs/fidelity/readings.md``, and ``docs/fidelity/v2_default.py``'s statistics do what its
claims table says (no simulation: the cells' CSVs are in the repository)."""

from __future__ import annotations

import importlib.util
import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
FIDELITY = ROOT / "docs" / "fidelity"


def _module(name: str):
    spec = importlib.util.spec_from_file_location(f"fidelity_{name}", FIDELITY / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses resolve their module by name
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def readings_map():
    return _module("readings_map")


@pytest.fixture(scope="module")
def v2_default():
    return _module("v2_default")


def test_the_committed_fit_is_the_rule_applied_to_the_committed_cells(readings_map):
    fit = json.loads((readings_map.OUT / "fit.json").read_text())
    for row, cell in zip(fit["candidates"], readings_map.calibration_cells(), strict=True):
        results = readings_map.cell_results(cell)
        assert row["press_mm"] == cell.press_mm and len(results) == 45
        assert row["inserted"] == sum(r.success for r in results)
        assert {k: tuple(v) for k, v in row["by_class"].items()} == \
            readings_map.counts_by_class(results)
    assert fit["fitted_press_mm"] == readings_map.fitted_press_mm() == 30.0


def test_the_committed_prediction_is_the_rule_applied_to_the_fitted_cell(readings_map):
    prediction = json.loads((readings_map.OUT / "prediction.json").read_text())
    cell = readings_map.Cell("analytic", 20, press_mm=prediction["fitted_press_mm"])
    by_class = readings_map.counts_by_class(readings_map.cell_results(cell))
    mean, interval, point = readings_map.predicted_counts(
        by_class, {"centre": 5, "axes": 20, "diagonals": 20})
    assert round(mean, 2) == prediction["predicted_inserted_30mm"]
    assert list(interval) == prediction["interval_95"]
    assert point == prediction["predicted_rate_30mm"]
    assert interval[0] <= mean <= interval[1]


def test_the_prediction_s_interval_widens_with_fewer_calibration_episodes(readings_map):
    """The Beta draws carry the calibration's uncertainty: the same rates on a tenth of the
    episodes give a wider interval, and a class at 0/n predicts 0 for it."""
    episodes = {"centre": 5, "axes": 20, "diagonals": 20}
    _, wide, _ = readings_map.predicted_counts({"centre": (1, 1), "axes": (2, 2),
                                                 "diagonals": (1, 2)}, episodes, draws=20_000)
    _, narrow, _ = readings_map.predicted_counts({"centre": (10, 10), "axes": (20, 20),
                                                   "diagonals": (10, 20)}, episodes,
                                                  draws=20_000)
    assert wide[1] - wide[0] > narrow[1] - narrow[0]
    _, _, point = readings_map.predicted_counts({"centre": (5, 5), "axes": (0, 20),
                                                 "diagonals": (0, 20)}, episodes, draws=1000)
    assert point == {"centre": 1.0, "axes": 0.0, "diagonals": 0.0}


def test_the_held_out_cell_is_reported_against_its_prediction(readings_map):
    """The held-out count the docs quote is the committed cell's, and it lies outside the
    interval: the docs say the prediction failed."""
    cell = readings_map.held_out_cells()[0]
    results = readings_map.cell_results(cell)
    inserted = sum(r.success for r in results)
    low, high = json.loads((readings_map.OUT / "prediction.json").read_text())["interval_95"]
    assert (len(results), inserted) == (45, 13) and not low <= inserted <= high
    text = " ".join((FIDELITY / "readings.md").read_text().split())
    assert f"13 of 45, outside the predicted {low}–{high}" in text


def test_the_bootstrap_of_the_time_claims(v2_default):
    """A real difference gives a CI that excludes 0, no difference one that holds it, and a
    group of fewer than 2 insertions no estimate."""
    rng = np.random.default_rng(0)
    slow, fast = rng.normal(20.0, 2.0, 30), rng.normal(10.0, 2.0, 30)
    point, low, high = v2_default.bootstrap([slow, fast], lambda a, b: a.mean() - b.mean(),
                                            draws=2000)
    assert 0 < low < point < high and point == pytest.approx(slow.mean() - fast.mean())
    same = rng.normal(10.0, 2.0, 30)
    _, low, high = v2_default.bootstrap([same, fast], lambda a, b: a.mean() - b.mean(),
                                        draws=2000)
    assert low < 0 < high
    assert all(math.isnan(v) for v in v2_default.bootstrap(
        [np.array([1.0]), fast], lambda a, b: a.mean() - b.mean()))


def test_the_claims_table_is_the_committed_cells(v2_default):
    """``claims.md``'s counts are the default cells' insertions per class."""
    times = {peg: v2_default.inserted_times(cell) for peg, cell in
             v2_default.DEFAULT_CELLS.items()}
    assert [len(times[20][k]) for k in ("centre", "axes", "diagonals")] == [5, 20, 14]
    assert [len(times[30][k]) for k in ("centre", "axes", "diagonals")] == [5, 8, 0]
    text = (v2_default.OUT / "claims.md").read_text()
    assert f"{times[20]['axes'].mean():.1f} ± {times[20]['axes'].std(ddof=1):.1f} s (20)" in text
