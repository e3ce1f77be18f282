"""One policy at several force budgets: F_max read from the evaluation, paired episodes, goal."""

from __future__ import annotations

import json
import math

import pytest

from pih_gym.evaluation.grid import EpisodeResult
from pih_gym.evaluation.report import write_results_csv
from pih_gym.experiments.budget_response import budget_response, main, read_evaluation


def episode(policy, k, success, time, peak):
    return EpisodeResult(policy=policy, peg_mm=20, dx_mm=float(k % 3), dy_mm=0.0, trial=k // 3,
                         seed=1000 + k, success=success,
                         insertion_time_s=time if success else math.nan, max_force_n=peak,
                         final_lateral_error_mm=0.0 if success else 3.0)


def evaluation_dir(path, results, budgets):
    """An evaluate --out directory: results.csv and a command.json with F_max per policy."""
    path.mkdir()
    write_results_csv(results, path / "results.csv")
    configs = {f"{policy}@20mm": {"force_budget_n": budget, "max_episode_s": 60.0}
               for policy, budget in budgets.items()}
    (path / "command.json").write_text(json.dumps({"configs": configs}))
    return path


def analytic():
    # inserts episodes 0-3 in 10 s; p95 peak ~145 N
    return [episode("analytic", k, k < 4, 10.0, 100.0 + 10 * k) for k in range(6)]


def learner(name, time, peak, inserts=(0, 1, 2, 3, 4)):
    return [episode(name, k, k in inserts, time, peak) for k in range(6)]


@pytest.fixture
def evaluations(tmp_path):
    # a tight budget: slower, gentler, one fewer insertion; a loose one: fast and rough
    tight = evaluation_dir(tmp_path / "tight", analytic() + learner("s0", 8.0, 90.0, (0, 1, 2, 3))
                           + learner("s1", 9.0, 95.0), {"analytic": 150.0, "s0": 100.0,
                                                         "s1": 100.0})
    loose = evaluation_dir(tmp_path / "loose", learner("s0", 4.0, 400.0)
                           + learner("s1", 4.2, 300.0), {"s0": 300.0, "s1": 300.0})
    ref_only = evaluation_dir(tmp_path / "ref", analytic(), {"analytic": 150.0})
    return [read_evaluation(p) for p in (tight, loose, ref_only)]


def test_each_budget_is_paired_with_the_reference_pooled_over_the_evaluations(evaluations):
    levels = budget_response(evaluations, groups={"seeds": "s*"})
    assert [level.budget_n for level in levels] == [100.0, 300.0]
    tight, loose = ({r.policy: r for r in level.rows} for level in levels)
    assert tight["s0"].inserted == 4 and tight["s0"].time_ratio == pytest.approx(0.8)
    assert tight["s1"].paired == 4 and tight["s1"].time_ratio == pytest.approx(0.9)
    # the loose budget's evaluation has no analytic rows: the reference comes from the others
    assert loose["analytic"].inserted == 4
    assert loose["s0"].time_ratio == pytest.approx(0.4)
    assert loose["s1"].peak_p95_n == pytest.approx(300.0)
    (group_tight,), (group_loose,) = (level.groups for level in levels)
    assert group_tight.members == 2 and group_tight.peak_p95_n[0] == pytest.approx(92.5)
    assert group_tight.meets_peak and not group_loose.meets_peak
    assert group_loose.meets_time and group_loose.time_ratio[0] == pytest.approx(0.41)
    assert group_loose.meets_success and not group_tight.meets_success


def test_missing_files_configs_and_reference_only_input_are_refused(tmp_path, evaluations):
    no_command = evaluation_dir(tmp_path / "no_command", analytic(), {})
    (no_command / "command.json").unlink()
    with pytest.raises(FileNotFoundError, match=r"no_command/command\.json"):
        read_evaluation(no_command)
    bare = evaluation_dir(tmp_path / "bare", learner("s2", 4.0, 50.0), {"other": 100.0})
    with pytest.raises(ValueError, match="no force_budget_n for 's2'"):
        read_evaluation(bare)
    unbudgeted = read_evaluation(evaluation_dir(tmp_path / "unbudgeted",
                                                 analytic() + learner("s3", 4.0, 50.0),
                                                 {"analytic": None, "s3": None}))
    assert unbudgeted.budget_n[("analytic", 20)] is None  # the reference needs none
    with pytest.raises(ValueError, match="'s3' on the 20 mm peg was evaluated without a force"):
        budget_response([unbudgeted])
    with pytest.raises(ValueError, match="no policy other than the reference"):
        budget_response([evaluations[2]])


def test_the_command_writes_tables_json_and_figure(tmp_path, evaluations, capsys):
    out = tmp_path / "out"
    dirs = [str(e.path) for e in evaluations]
    assert main([*dirs, "--group", "seeds=s*", "--out", str(out)]) == 0
    text = (out / "budget_response.md").read_text()
    assert "| seeds seed" not in text  # members named s0, s1 are listed as 'seeds: s0'
    assert "| seeds: s0 | 100 | 4/6 | 0.80 (4) | 90 / 90 / 90 | yes |" in text
    assert "| seeds: s0 | 300 | 5/6 | 0.40 (4) | 400 / 400 / 400 | no |" in text
    assert "| seeds | 300 | 2 |" in text
    assert (out / "budget_response.png").stat().st_size > 10_000
    levels = json.loads((out / "budget_response.json").read_text())["levels"]
    assert [level["budget_n"] for level in levels] == [100.0, 300.0]
    with pytest.raises(SystemExit):
        main([str(tmp_path / "nowhere"), "--out", str(out)])
    assert "results.csv" in capsys.readouterr().err
