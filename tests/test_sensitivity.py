"""The sensitivity map (issue 12, item 4): its cases, its episodes and its outputs."""

from __future__ import annotations

import csv

import pytest

from pih_gym.designs import DEFAULT_DELTA_SET_M
from pih_gym.evaluation import episode_seed
from pih_gym.experiments import sensitivity as sens


def test_every_group_has_one_default_and_the_default_env_runs_once():
    groups = {c.group for c in sens.CASES}
    assert len(groups) == 7
    for group in groups:
        assert sum(c.default for c in sens.CASES if c.group == group) == 1
    distinct = sens.distinct_cases(sens.CASES)
    plain = [c for c in distinct if not c.env_kwargs and c.delta_set_m == DEFAULT_DELTA_SET_M]
    assert len(plain) == 1 and len(distinct) == len(sens.CASES) - len(groups) + 1


def test_the_theory_column_follows_the_case():
    """At μ = 0.1 the theory inserts at the centre and the axes (5/9); at μ = 0 everywhere;
    a larger δ_set (7 mm) designs a larger cross term that reaches the diagonals too."""
    by_name = {c.name: c for c in sens.CASES}
    assert sens.theory_inserts(by_name["friction μ: 0.1"], 20) == 5
    assert sens.theory_inserts(by_name["friction μ: 0"], 20) == 9
    assert sens.theory_inserts(by_name["δ_set: 7 mm"], 20) == 9
    # no term for the chamfer: the default's
    assert sens.theory_inserts(by_name["hole chamfer: 0.5 mm"], 30) == 5


def test_a_small_map_runs_on_the_evaluation_seeds_and_writes_its_outputs(tmp_path):
    cases = tuple(c for c in sens.CASES if c.group == "hole chamfer")[:2]
    rows = sens.run_sensitivity(cases, pegs=(20,), trials=1, horizon_s=0.2,
                                locations=[(0.0, 0.0), (5.0, 0.0)], progress=False)
    assert [(c.label, r.dx_mm, r.steps) for c, r in rows] == [
        ("0 mm", 0.0, 4), ("0 mm", 5.0, 4), ("0.2 mm", 0.0, 4), ("0.2 mm", 5.0, 4)]
    assert [r.seed for _, r in rows] == [episode_seed(0, i, 0) for i in (0, 1)] * 2
    sens.write_csv(rows, tmp_path / "results.csv")
    with (tmp_path / "results.csv").open() as handle:
        table = list(csv.DictReader(handle))
    assert len(table) == 4 and table[2]["env_kwargs"] == '{"chamfer_m": 0.0002}'
    summary = sens.summary_rows(rows)
    text = sens.markdown(summary, 0.2, 1, "test")
    assert "| hole chamfer | 0.2 mm | 20 mm | 0/2 |" in text
    sens.figure(summary, tmp_path / "sensitivity.png", 0.2, 1)
    assert (tmp_path / "sensitivity.png").stat().st_size > 10_000


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError, match="trials"):
        sens.run_sensitivity(trials=0)
    with pytest.raises(ValueError, match="horizon_s"):
        sens.run_sensitivity(horizon_s=-1.0)
