"""The paper's induction experiment (Sec. III-B): `pih-gym reproduce-induction`."""

from __future__ import annotations

import csv

import numpy as np
import pytest

from pih_gym.cli import main
from pih_gym.experiments.induction import CSV_COLUMNS, InductionConfig

K_YY = 500.0

pytestmark = pytest.mark.slow  # every test reads one ~10 s run of the experiment


@pytest.fixture(scope="module")
def induction(tmp_path_factory):
    out = tmp_path_factory.mktemp("induction")
    assert main(["reproduce-induction", "--out", str(out)]) == 0
    with open(out / "induction.csv") as f:
        rows = list(csv.DictReader(f))
    return out, rows


def _rows(rows, kind, mu):
    return [r for r in rows if r["kind"] == kind and float(r["mu"]) == mu]


def test_outputs_written(induction):
    out, rows = induction
    with open(out / "induction.csv") as f:
        assert tuple(next(csv.reader(f))) == CSV_COLUMNS
    config = InductionConfig()
    assert len(rows) == len(config.frictions) * (
        len(config.asymmetric_designs_mm) + len(config.symmetric_designs_mm)
    )
    assert (out / "induction.png").stat().st_size > 20_000


def test_frictionless_asymmetric_response_equals_design(induction):
    _, rows = induction
    asymmetric = _rows(rows, "asymmetric", 0.0)
    assert [float(r["design_mm"]) for r in asymmetric] == [20.0, 30.0, 60.0, 120.0]
    for row in asymmetric:
        assert float(row["response_mm"]) == pytest.approx(float(row["design_mm"]), rel=0.05)


def test_frictionless_symmetric_design_rule_reaches_its_induction(induction):
    _, rows = induction
    for row in _rows(rows, "symmetric", 0.0):
        assert float(row["response_mm"]) == pytest.approx(float(row["design_mm"]), rel=0.05)


def test_normal_force_settles_at_15_newton_without_friction(induction):
    _, rows = induction
    for row in _rows(rows, "asymmetric", 0.0) + _rows(rows, "symmetric", 0.0):
        assert float(row["settled_fz_n"]) == pytest.approx(15.0, rel=0.05), row


def test_friction_response_lies_between_friction_bound_and_design(induction):
    """μ = 0.4: design − μ f_z / k_yy ≤ response ≤ design, growing with the design."""
    _, rows = induction
    asymmetric = _rows(rows, "asymmetric", 0.4)
    responses = [float(r["response_mm"]) for r in asymmetric]
    for row, response in zip(asymmetric, responses, strict=True):
        design = float(row["design_mm"])
        fz = float(row["settled_fz_n"])
        assert fz == pytest.approx(15.0, rel=0.05), row
        lower = design - 0.4 * 15.0 / K_YY * 1e3
        assert lower - 0.5 <= response <= design + 0.5, row
    assert np.all(np.diff(responses) > 0)
