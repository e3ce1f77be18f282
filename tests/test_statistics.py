"""The peak statistics and the paired hierarchical bootstrap on synthetic data with known
answers (:mod:`pih_gym.evaluation.statistics`), and their use in the comparison tables."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from pih_gym.evaluation.grid import EpisodeResult
from pih_gym.evaluation.statistics import (
    cvar,
    drop_peaks,
    hierarchical_bootstrap_ratio,
    inserted_peaks,
    p95,
    row_cvar,
)
from pih_gym.experiments.protocol_comparison import compare, group_bootstrap, group_rows, markdown

NAN = math.nan


# ----------------------------------------------------------------------------- p95, CVaR
def test_cvar_is_the_mean_of_the_worst_tenth():
    assert cvar(np.arange(1.0, 11.0)) == pytest.approx(10.0)
    assert cvar(np.arange(1.0, 21.0)) == pytest.approx(19.5)  # mean of 19 and 20
    assert cvar(np.arange(1.0, 101.0)) == pytest.approx(np.mean(np.arange(91.0, 101.0)))
    assert cvar([3.0, 1.0, 2.0]) == 3.0  # fewer than 10 values: the largest
    assert cvar([1.0, NAN, 5.0, NAN]) == 5.0
    assert math.isnan(cvar([])) and math.isnan(cvar([NAN]))
    # not an order statistic: 15 values, the tail 1.5 values = the max and half the next
    values = np.arange(1.0, 16.0)
    assert cvar(values) == pytest.approx((15.0 + 0.5 * 14.0) / 1.5)
    assert cvar(values, 0.5) == pytest.approx((0.5 * 8.0 + sum(values[8:])) / 7.5)
    rows = row_cvar(np.array([np.arange(1.0, 11.0), [NAN] * 10, [5.0] + [NAN] * 9]))
    np.testing.assert_allclose(rows, [10.0, NAN, 5.0])
    with pytest.raises(ValueError, match="level must be"):
        cvar([1.0], 1.0)


def test_p95_skips_nan_and_matches_numpy():
    values = np.arange(1.0, 46.0)
    assert p95(values) == pytest.approx(np.percentile(values, 95))
    assert p95(np.r_[values, NAN]) == p95(values)
    assert math.isnan(p95([]))


def test_per_insertion_peaks_are_the_inserted_episodes_only():
    results = [EpisodeResult("a", 20, 0.0, 0.0, k, k, k % 2 == 0, 1.0 if k % 2 == 0 else NAN,
                             100.0 + k, 0.0, drop_peak_n=50.0 + k if k % 2 == 0 else NAN)
               for k in range(6)]
    np.testing.assert_array_equal(inserted_peaks(results), [100.0, 102.0, 104.0])
    np.testing.assert_array_equal(drop_peaks(results), [50.0, 52.0, 54.0])


# ----------------------------------------------------------------------------- bootstrap
def test_a_policy_equal_to_the_reference_has_ratio_one_in_every_replicate():
    """Pairing: the same episodes are drawn for both, so identical values give exactly 1; an
    unpaired bootstrap would spread around 1."""
    ref = np.random.default_rng(0).uniform(50, 400, 45)
    for statistic, seeds in (("mean", 3), ("cvar", 3), ("p95", 1)):
        # (the linear p95 of a pool holding a seed twice is not the seed's own: one seed)
        est = hierarchical_bootstrap_ratio(np.tile(ref, (seeds, 1)), ref, statistic)
        assert (est.point, est.low, est.high) == pytest.approx((1.0, 1.0, 1.0))
        assert est.replicates == 2000 and est.members == seeds and est.episodes == 45


def test_a_scaled_policy_has_the_scale_as_its_exact_ratio():
    ref = np.random.default_rng(1).uniform(50, 400, 60)
    for statistic, seeds in (("p95", 1), ("cvar", 2)):
        est = hierarchical_bootstrap_ratio(np.tile(2.5 * ref, (seeds, 1)), ref, statistic)
        assert (est.point, est.low, est.high) == pytest.approx((2.5, 2.5, 2.5))
    diff = hierarchical_bootstrap_ratio(np.tile(ref + 3.0, (2, 1)), ref, "mean", difference=True)
    assert (diff.point, diff.low, diff.high) == pytest.approx((3.0, 3.0, 3.0))


def test_seed_resampling_spreads_the_ratio_over_the_seeds():
    """Seed 0 is the reference, seed 1 three times it. Drawing two seeds: both seed 0 (1/4)
    gives 1, both seed 1 (1/4) gives 3, one of each (1/2) gives 2 for the mean; so the 95 %
    CI is [1, 3]. Seeds fixed: always 2."""
    ref = np.random.default_rng(2).uniform(10, 20, 30)
    policy = np.stack([ref, 3.0 * ref])
    hier = hierarchical_bootstrap_ratio(policy, ref, "mean", replicates=4000)
    assert hier.point == pytest.approx(2.0)
    assert (hier.low, hier.high) == pytest.approx((1.0, 3.0))
    assert hier.decidable
    fixed = hierarchical_bootstrap_ratio(policy, ref, "mean", resample_seeds=False)
    assert (fixed.low, fixed.high) == pytest.approx((2.0, 2.0))
    assert not fixed.decidable  # seeds fixed: no seed variance in the CI


def test_the_reference_is_resampled_too():
    """A constant policy (c = 2) against a reference of 1s and 3s (mean 2, sd 1, 400
    episodes): the ratio's spread is the reference's alone, c / (2 ± 1.96 / 20)."""
    ref = np.tile([1.0, 3.0], 200)
    est = hierarchical_bootstrap_ratio(np.full((2, 400), 2.0), ref, "mean", replicates=4000)
    assert est.point == pytest.approx(1.0)
    assert est.low == pytest.approx(2.0 / (2.0 + 1.96 / 20), abs=0.01)
    assert est.high == pytest.approx(2.0 / (2.0 - 1.96 / 20), abs=0.01)


def test_nan_marks_episodes_that_do_not_count_and_one_seed_is_not_decidable():
    ref = np.array([100.0, 200.0, NAN, 300.0])  # the reference's insertions
    policy = np.array([[NAN, 100.0, 150.0, 150.0]])  # one seed: its insertions
    est = hierarchical_bootstrap_ratio(policy, ref, "p95")
    assert est.point == pytest.approx(np.percentile([100, 150, 150], 95)
                                      / np.percentile([100, 200, 300], 95))
    assert est.members == 1 and not est.decidable
    assert est.format().startswith(f"{est.point:.2f} (")
    none = hierarchical_bootstrap_ratio(np.full((2, 3), NAN), np.ones(3), "p95")
    assert math.isnan(none.point) and math.isnan(none.high) and not none.decidable
    assert none.format() == "—"


def test_the_same_bootstrap_seed_gives_the_same_ci():
    rng = np.random.default_rng(3)
    policy, ref = rng.uniform(50, 300, (3, 40)), rng.uniform(50, 300, 40)
    a = hierarchical_bootstrap_ratio(policy, ref, "cvar", seed=7)
    b = hierarchical_bootstrap_ratio(policy, ref, "cvar", seed=7)
    c = hierarchical_bootstrap_ratio(policy, ref, "cvar", seed=8)
    assert a == b and (a.low, a.high) != (c.low, c.high)


@pytest.mark.parametrize(("policy", "reference", "kwargs", "message"), [
    (np.ones(3), np.ones(3), {}, r"\(seeds, episodes\)"),
    (np.ones((2, 3)), np.ones(4), {}, "reference values must be"),
    (np.ones((2, 3)), np.ones(3), {"statistic": "median"}, "statistic must be one of"),
    (np.ones((2, 3)), np.ones(3), {"replicates": 10}, "replicates must be"),
    (np.ones((2, 3)), np.ones(3), {"confidence": 95}, "confidence must be"),
])
def test_bad_bootstrap_arguments_are_refused(policy, reference, kwargs, message):
    with pytest.raises(ValueError, match=message):
        hierarchical_bootstrap_ratio(policy, reference, **kwargs)


def test_one_policy_s_statistic_has_its_own_bootstrap_ci():
    """:func:`bootstrap_statistic`: the statistic of the pooled non-NaN values; seeds 10 and 30
    (constant) drawn two at a time give the mean 10, 20 or 30, so the 95 % CI is [10, 30];
    seeds fixed, 20 in every replicate; (E,) is one seed."""
    from pih_gym.evaluation.statistics import bootstrap_statistic

    values = np.array([[10.0] * 30, [30.0] * 30])
    est = bootstrap_statistic(values, "mean", replicates=4000)
    assert (est.point, est.low, est.high) == pytest.approx((20.0, 10.0, 30.0))
    assert est.members == 2 and est.episodes == 30 and est.decidable
    fixed = bootstrap_statistic(values, "mean", resample_seeds=False)
    assert (fixed.low, fixed.high) == pytest.approx((20.0, 20.0))
    peaks = np.array([100.0, NAN, 300.0, 200.0])
    one = bootstrap_statistic(peaks)
    assert one.point == pytest.approx(np.percentile([100, 200, 300], 95))
    assert 100.0 <= one.low <= one.point <= one.high <= 300.0 and one.members == 1
    assert bootstrap_statistic(peaks, seed=3) == bootstrap_statistic(peaks, seed=3)
    assert math.isnan(bootstrap_statistic([NAN, NAN]).point)
    with pytest.raises(ValueError, match="values must be"):
        bootstrap_statistic(np.ones((2, 2, 2)))
    with pytest.raises(ValueError, match="statistic must be"):
        bootstrap_statistic(peaks, "median")


# ----------------------------------------------------------------------------- in the tables
def _episode(policy, k, success, time, peak, drop=NAN):
    return EpisodeResult(policy=policy, peg_mm=20, dx_mm=float(k % 5), dy_mm=0.0, trial=k // 5,
                         seed=1000 + k, success=success,
                         insertion_time_s=time if success else NAN, max_force_n=peak,
                         final_lateral_error_mm=0.0, drop_peak_n=drop if success else NAN)


def _reference():
    # inserts the even episodes (peaks 200..) in 10 s; fails the odd ones at 40 N
    return [_episode("analytic", k, k % 2 == 0, 10.0, 200.0 + k if k % 2 == 0 else 40.0,
                     drop=150.0 + k) for k in range(20)]


def _learner(name, time, scale, inserts_all=True):
    # inserts every episode: the even ones at `scale` × the reference's peak, the odd ones
    # (which the reference fails) at 180 N
    return [_episode(name, k, inserts_all or k % 2 == 0, time,
                     scale * (200.0 + k) if k % 2 == 0 else 180.0, drop=scale * (150.0 + k))
            for k in range(20)]


def test_per_insertion_statistics_do_not_charge_a_policy_for_inserting():
    """The learner inserts twice as often; its added insertions peak at 180 N, below the
    reference's 200+ N insertions but far above the reference's 40 N failures: the
    all-episode p95 ratio is < 1 only per insertion."""
    rows = compare(_reference() + _learner("gentle/seed0", 6.0, 0.9)
                   + _learner("gentle/seed1", 6.0, 0.9), groups={"gentle": "gentle/*"})
    ref, one, _ = rows
    assert ref.inserted_peak_p95_n == pytest.approx(p95(200.0 + np.arange(0, 20, 2)))
    assert one.inserted == 20 and one.inserted_peak_p95_n < ref.inserted_peak_p95_n
    assert one.drop_peak_p95_n == pytest.approx(0.9 * p95(150.0 + np.arange(20)))
    assert one.inserted_p95_ratio[0] < 1.0
    (group,) = group_rows(rows, results=_reference() + _learner("gentle/seed0", 6.0, 0.9)
                          + _learner("gentle/seed1", 6.0, 0.9))
    b = group.bootstrap
    assert b.members == 2 and b.episodes == 20
    assert b.success_difference.point == pytest.approx(0.5)
    assert b.time_ratio.point == pytest.approx(0.6) and b.time_ratio.high == pytest.approx(0.6)
    # on the episodes both insert the learner is exactly 0.9 × the reference
    assert (b.shared_p95_ratio.low, b.shared_p95_ratio.high) == pytest.approx((0.9, 0.9))
    assert b.drop_p95_ratio.point == pytest.approx(
        0.9 * p95(np.tile(150.0 + np.arange(20), 2)) / p95(150.0 + np.arange(0, 20, 2)))
    assert b.inserted_p95_ratio.high <= 1.0
    assert b.meets_success and b.meets_time and b.meets_peak and b.meets_goal


def test_a_group_of_one_seed_reports_its_goal_as_not_decidable():
    results = _reference() + _learner("solo/seed0", 6.0, 0.5)
    rows = compare(results, groups={"solo": "solo/*"})
    (group,) = group_rows(rows, results=results)
    assert group.members == 1 and not group.decidable
    assert group.meets_success is None and group.meets_time is None
    assert group.meets_peak is None and group.meets_goal is None
    assert not group.bootstrap.decidable and group.bootstrap.meets_goal is None
    text = markdown(rows, [group])
    assert text.count("not decidable (one member)") == 2  # both group tables
    assert "yes / yes" not in text


def test_a_harsh_group_fails_the_per_insertion_goal_on_the_ci():
    results = _reference() + _learner("harsh/seed0", 6.0, 1.5) + _learner("harsh/seed1", 6.0, 1.4)
    b = group_bootstrap(results, ["harsh/seed0", "harsh/seed1"], 20)
    assert b.inserted_p95_ratio.low > 1.0 and b.meets_peak is False and b.meets_goal is False
    with pytest.raises(ValueError, match="no episodes of"):
        group_bootstrap(results, ["missing"], 20)


def test_the_comparison_command_writes_the_bootstrap_tables_and_json(tmp_path):
    import json

    from pih_gym.evaluation.report import write_results_csv
    from pih_gym.experiments.protocol_comparison import main

    results = _reference() + _learner("gentle/seed0", 6.0, 0.9) + _learner("gentle/seed1", 6.0, 0.9)
    path = write_results_csv(results, tmp_path / "results.csv")
    assert main([str(path), "--group", "gentle=gentle/*", "--out", str(tmp_path / "out")]) == 0
    text = (tmp_path / "out" / "comparison.md").read_text()
    assert "### Paired hierarchical bootstrap" in text
    assert "| gentle | 20 mm | 2 | 20 | 0.50 (" in text and "| yes / yes / yes |" in text
    (group,) = json.loads((tmp_path / "out" / "comparison.json").read_text())["group_rows"]
    assert group["decidable"] and group["bootstrap"]["meets_goal"] is True
    assert group["bootstrap"]["drop_p95_ratio"]["point"] == pytest.approx(
        0.9 * p95(np.tile(150.0 + np.arange(20), 2)) / p95(150.0 + np.arange(0, 20, 2)),
        rel=1e-5)


def test_a_group_that_never_inserts_fails_the_goal_rather_than_being_undecidable():
    never = [dataclasses.replace(r, success=False, insertion_time_s=NAN, drop_peak_n=NAN)
             for r in _learner("never/seed0", 6.0, 0.5) + _learner("never/seed1", 6.0, 0.5)]
    b = group_bootstrap(_reference() + never, ["never/seed0", "never/seed1"], 20)
    assert b.decidable and math.isnan(b.time_ratio.point)
    assert b.meets_success is False and b.meets_time is False and b.meets_goal is False


# ----------------------------------------------------------------------------- known bugs
# Each test below fails on a deliberate bug that the tests above let pass (issue 37's audit
# found five; the last three are ours). The bug each one catches is named in its docstring.
def _run(policy, success, peaks, times=10.0, peg=20):
    """Episodes ``k`` of ``policy``: inserted where ``success[k]``, peak ``peaks[k]`` [N],
    insertion time ``times[k]`` [s] (or one time for all)."""
    times = np.broadcast_to(np.asarray(times, dtype=float), (len(success),))
    return [EpisodeResult(policy=policy, peg_mm=peg, dx_mm=float(k % 5), dy_mm=0.0,
                          trial=k // 5, seed=1000 + k, success=bool(s),
                          insertion_time_s=float(t) if s else NAN, max_force_n=float(f),
                          final_lateral_error_mm=0.0) for k, (s, f, t)
            in enumerate(zip(success, peaks, times, strict=True))]


def test_the_per_insertion_ratio_is_over_the_insertions_not_over_all_episodes():
    """Bug (a): a per-insertion p95 ratio computed over all episodes. The policy inserts the
    reference's episodes with the same peaks, and fails the others pressing at 500 N (the
    reference fails them at 40 N): per insertion the ratio is the pool's p95 over the
    reference's, ~1; over all episodes it would be ~2.3."""
    n = 20
    inserted = np.arange(n) % 2 == 0
    peaks = 200.0 + np.arange(n)
    results = (_run("analytic", inserted, np.where(inserted, peaks, 40.0))
               + _run("p/seed0", inserted, np.where(inserted, peaks, 500.0))
               + _run("p/seed1", inserted, np.where(inserted, peaks, 500.0)))
    b = group_bootstrap(results, ["p/seed0", "p/seed1"], 20)
    own = peaks[inserted]
    expected = p95(np.tile(own, 2)) / p95(own)
    assert b.inserted_p95_ratio.point == pytest.approx(expected)
    assert b.inserted_cvar_ratio.point == pytest.approx(1.0)
    assert b.peak_p95_ratio.point > 2.0  # the all-episode ratio, for contrast
    _, one, _ = compare(results, groups={"p": "p/*"})
    assert one.inserted_peak_p95_n == pytest.approx(p95(own))
    assert one.inserted_p95_ratio[0] == pytest.approx(1.0)


def test_the_time_reference_is_the_reference_on_the_shared_insertions_only():
    """Bug (b): a time reference not restricted to the episodes both insert. The reference
    inserts episodes 0-9 in 10 s and 10-19 in 50 s; the policy inserts 0-9 only, in 5 s: the
    ratio is 5 / 10 = 0.5 in every replicate, where the reference's mean over all its own
    insertions (30 s) would give 1/6."""
    n = 20
    ref_times = np.where(np.arange(n) < 10, 10.0, 50.0)
    mine = np.arange(n) < 10
    results = (_run("analytic", np.ones(n, bool), np.full(n, 100.0), ref_times)
               + _run("p/seed0", mine, np.full(n, 100.0), 5.0)
               + _run("p/seed1", mine, np.full(n, 100.0), 5.0))
    b = group_bootstrap(results, ["p/seed0", "p/seed1"], 20)
    assert (b.time_ratio.point, b.time_ratio.low, b.time_ratio.high) == pytest.approx(
        (0.5, 0.5, 0.5))
    _, one, _ = compare(results, groups={"p": "p/*"})
    assert (one.time_ratio, one.reference_time_s, one.paired) == pytest.approx((0.5, 10.0, 10))


def test_per_seed_reference_rows_are_drawn_with_their_seeds():
    """Bug (c): the (S, E) reference rows (what counts for seed s: the episodes both s and the
    reference insert) not drawn with the seeds. Seed 0 counts the first half of the episodes
    at ~10, seed 1 the second half at ~100, each exactly twice the reference's values there:
    every replicate's ratio is 2 only if the reference's rows follow the drawn seeds."""
    rng = np.random.default_rng(4)
    e = 40
    ref = np.full((2, e), NAN)
    ref[0, : e // 2] = rng.uniform(5, 15, e // 2)
    ref[1, e // 2:] = rng.uniform(50, 150, e // 2)
    for statistic in ("mean", "p95"):
        est = hierarchical_bootstrap_ratio(2.0 * ref, ref, statistic)
        assert (est.point, est.low, est.high) == pytest.approx((2.0, 2.0, 2.0))


def test_the_ci_is_95_percent():
    """Bug (d): a 90 % CI in place of the 95 % one. The bootstrap of the mean of 400 values is
    close to normal with the standard deviation sd / √400 (sd with ddof 0): a 95 % percentile
    CI spans ±1.96 of it, a 90 % one ±1.64. And the comparison tables use that level."""
    from pih_gym.evaluation.statistics import CONFIDENCE, bootstrap_statistic

    assert CONFIDENCE == 0.95
    values = np.random.default_rng(5).normal(0.0, 1.0, 400)
    se = values.std() / math.sqrt(values.size)
    for est in (hierarchical_bootstrap_ratio(np.zeros((1, 400)), values, "mean",
                                             difference=True, resample_seeds=False,
                                             replicates=4000),
                bootstrap_statistic(values, "mean", replicates=4000)):
        assert 1.85 < 0.5 * (est.high - est.low) / se < 2.07
    results = _reference() + _learner("p/seed0", 6.0, 0.9, False) + _learner("p/seed1", 6.0, 1.1)
    b = group_bootstrap(results, ["p/seed0", "p/seed1"], 20)
    success = np.array([[float(r.success) for r in _learner(f"p/seed{s}", 6.0, 1.0, s == 1)]
                        for s in (0, 1)])
    direct = hierarchical_bootstrap_ratio(success, [float(r.success) for r in _reference()],
                                          "mean", difference=True, confidence=0.95)
    assert (b.success_difference.low, b.success_difference.high) == (direct.low, direct.high)


def _estimate(point, low, high):
    from pih_gym.evaluation.statistics import RatioEstimate

    return RatioEstimate(point=point, low=low, high=high, members=3, episodes=90,
                         replicates=2000)


@pytest.mark.parametrize(("success", "time", "peak", "marks"), [
    ((0.2, 0.05, 0.35), (0.5, 0.4, 0.7), (0.8, 0.6, 0.95), (True, True, True)),
    ((0.2, -0.01, 0.35), (0.5, 0.4, 0.7), (0.8, 0.6, 0.95), (False, True, True)),
    ((0.2, 0.05, 0.35), (0.7, 0.5, 0.85), (0.8, 0.6, 0.95), (True, False, True)),
    ((0.2, 0.05, 0.35), (0.5, 0.4, 0.7), (0.9, 0.7, 1.05), (True, True, False)),
])
def test_the_goal_is_judged_on_the_ci_end_not_the_point(success, time, peak, marks):
    """Bug (e): goal checks on the point estimate. Each failing row's point meets its
    condition (success +0.2 ≥ 0, time 0.7 ≤ 0.8, peak 0.9 ≤ 1) but its CI's unfavourable end
    does not."""
    from pih_gym.experiments.protocol_comparison import GroupBootstrap

    estimate = _estimate(NAN, NAN, NAN)
    b = GroupBootstrap(members=3, episodes=90, success_difference=_estimate(*success),
                       time_ratio=_estimate(*time), peak_p95_ratio=estimate,
                       inserted_p95_ratio=_estimate(*peak), inserted_cvar_ratio=estimate,
                       drop_p95_ratio=estimate, shared_p95_ratio=estimate)
    assert (b.meets_success, b.meets_time, b.meets_peak) == marks
    assert b.meets_goal is all(marks)


def test_episodes_are_paired_by_their_key_not_by_their_position():
    """Bug (f): pairing by position in the results. Shuffled, the same episodes give the same
    estimates; with one episode missing from one seed, the others are still paired by key.
    Seed 0 inserts the reference's episodes (the even ones) in 6 s, seed 1 every one in 7 s,
    the reference in 10 s."""
    members = ["p/seed0", "p/seed1"]
    results = _reference() + _learner("p/seed0", 6.0, 0.9, False) + _learner("p/seed1", 7.0, 1.1)
    ordered = group_bootstrap(results, members, 20)
    shuffled = [results[i] for i in np.random.default_rng(6).permutation(len(results))]
    assert group_bootstrap(shuffled, members, 20) == ordered
    assert [(r.time_ratio, r.paired) for r in compare(shuffled, groups={"p": "p/*"})[1:]] == [
        (pytest.approx(0.6), 10), (pytest.approx(0.7), 10)]
    # episode 0 (even, inserted by all) missing from seed 0: 19 episodes, 9 + 9 shared ones
    fewer = group_bootstrap([r for r in shuffled if (r.policy, r.seed) != ("p/seed0", 1000)],
                            members, 20)
    assert fewer.episodes == 19
    assert (fewer.time_ratio.point, fewer.time_ratio.high) == pytest.approx((0.65, 0.7))


def test_a_policy_s_failures_stay_in_the_pairing_of_its_per_insertion_ratio():
    """Bug (g): the policy's non-inserted episodes dropped before it is paired with the
    reference. The per-insertion ratio of a row is the policy's p95 over its insertions over
    the reference's over *its* insertions on the same episodes: dropping the episodes the
    policy fails drops the reference's insertions there too (here its hardest, 400 N)."""
    n = 20
    ref_peaks = np.where(np.arange(n) < 15, 200.0, 400.0)
    results = (_run("analytic", np.ones(n, bool), ref_peaks)
               + _run("p/seed0", np.arange(n) < 15, np.full(n, 200.0)))
    _, one = compare(results)
    assert one.inserted_p95_ratio[0] == pytest.approx(200.0 / p95(ref_peaks))
    assert one.inserted_p95_ratio[0] < 0.6


def test_each_seed_s_shared_insertions_are_its_own():
    """Bug (h): the shared-insertion reference of every seed built from one seed's insertions.
    Seed 0 inserts episodes 0-9 and seed 1 episodes 10-19, each in half the reference's time
    there (10 s, then 50 s): the time ratio is 0.5 in every replicate only if each seed is
    paired with the reference on its own insertions."""
    n = 20
    ref_times = np.where(np.arange(n) < 10, 10.0, 50.0)
    results = (_run("analytic", np.ones(n, bool), np.full(n, 100.0), ref_times)
               + _run("p/seed0", np.arange(n) < 10, np.full(n, 100.0), 0.5 * ref_times)
               + _run("p/seed1", np.arange(n) >= 10, np.full(n, 100.0), 0.5 * ref_times))
    b = group_bootstrap(results, ["p/seed0", "p/seed1"], 20)
    assert (b.time_ratio.point, b.time_ratio.low, b.time_ratio.high) == pytest.approx(
        (0.5, 0.5, 0.5))
    assert (b.shared_p95_ratio.low, b.shared_p95_ratio.high) == pytest.approx((1.0, 1.0))
