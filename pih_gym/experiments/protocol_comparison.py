"""Policies compared on the same evaluation episodes: success, time where both insert, peaks.

The inputs are ``results.csv`` files of ``pih-gym evaluate`` run with the same grid, trials,
horizon and seed, so episode ``(peg, dx, dy, trial)`` has the same seed and hole for every
policy. Against a reference policy (default ``analytic``), per policy and peg:

* ``inserted`` of ``episodes``;
* ``time_ratio``: the mean insertion time over the episodes that both the policy and the
  reference insert, over the reference's mean on the same episodes (< 1: faster), with the
  number of those ``paired`` episodes;
* the peak measured force over each episode, its median, p95 and max over all episodes [N];
* the same peaks on the ``paired`` episodes only, the policy's and the reference's median and
  p95 [N]: a policy that inserts where the reference fails adds insertions, each with its
  drop into the hole, to its peaks over all episodes; on the paired episodes both made the
  same insertions.

Policies are put into groups by ``--group NAME=PATTERN`` (``fnmatch`` on the policy name, e.g.
the training seeds of one configuration); a group gives the mean ± 95 % CI half-width over its
members (Student t, :func:`pih_gym.sweep.stats.mean_ci`) of the success rate, the time ratio and
the p95 peak (and, beside the goal, the ratio of the p95 peaks on the paired episodes), and
the goal of the issue "Learned stiffness that beats the analytic design
gently", judged on the CI's unfavourable end: success rate ≥ the reference's, time ratio ≤ 0.8,
p95 peak ≤ the reference's.

A p95 over 45 episodes is set by their two or three worst, so it moves between sets of
episodes (``pih-gym evaluate --seed S``). ``--set RESULTS.csv [...]``, repeated once per seed S,
compares over the sets pooled instead (:func:`pool_episode_sets`).

``python -m pih_gym.experiments.protocol_comparison RESULTS.csv [...] --group NAME=PATTERN
--out DIR`` (or ``--set … --set …`` in place of the ``RESULTS.csv``) writes
``DIR/comparison.md``, ``DIR/comparison.json`` and ``DIR/comparison.png``
(success against p95 peak per policy, one panel per peg) and prints the markdown.
"""

from __future__ import annotations

import argparse
import dataclasses
import fnmatch
import json
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from pih_gym.evaluation.grid import EpisodeResult
from pih_gym.evaluation.report import read_results_csv
from pih_gym.plots import legend_label
from pih_gym.sweep.stats import format_mean_ci, mean_ci

FASTER_BY = 0.8
"""The goal's time ratio: at least 20 % faster where both insert."""


@dataclass(frozen=True)
class PolicyRow:
    """One policy on one peg against the reference (module docstring)."""

    policy: str
    group: str
    peg_mm: int
    inserted: int
    episodes: int
    paired: int
    time_s: float
    """Mean insertion time over the paired episodes [s] (NaN if none)."""
    reference_time_s: float
    time_ratio: float
    peak_median_n: float
    peak_p95_n: float
    peak_max_n: float
    paired_peak_median_n: float
    """Median of the policy's peaks over the paired episodes [N] (NaN if none)."""
    paired_peak_p95_n: float
    reference_paired_peak_median_n: float
    """The reference's median peak over the same paired episodes [N]."""
    reference_paired_peak_p95_n: float

    @property
    def paired_peak_p95_ratio(self) -> float:
        """The policy's p95 peak over the paired episodes over the reference's (< 1: gentler
        on the same insertions)."""
        return self.paired_peak_p95_n / self.reference_paired_peak_p95_n if self.paired \
            else math.nan

    @property
    def success_rate(self) -> float:
        return self.inserted / self.episodes if self.episodes else math.nan


@dataclass(frozen=True)
class GroupRow:
    """Mean and 95 % CI half-width over a group's policies, and the goal on the CI's ends."""

    group: str
    peg_mm: int
    members: int
    success_rate: tuple[float, float]
    time_ratio: tuple[float, float]
    peak_p95_n: tuple[float, float]
    paired_peak_p95_ratio: tuple[float, float]
    """Mean ± CI of :attr:`PolicyRow.paired_peak_p95_ratio` (not part of the goal)."""
    reference_success_rate: float
    reference_peak_p95_n: float
    meets_success: bool
    meets_time: bool
    meets_peak: bool

    @property
    def meets_goal(self) -> bool:
        return self.meets_success and self.meets_time and self.meets_peak


def _episode_key(r: EpisodeResult) -> tuple[int, float, float, int]:
    return (r.peg_mm, r.dx_mm, r.dy_mm, r.trial)


def _outcome(r: EpisodeResult) -> tuple:
    return (r.success, r.max_force_n, None if math.isnan(r.insertion_time_s)
            else r.insertion_time_s)


def group_of(policy: str, groups: Mapping[str, str]) -> str:
    """The first group whose pattern matches ``policy``, else the policy's own name."""
    for name, pattern in groups.items():
        if fnmatch.fnmatchcase(policy, pattern):
            return name
    return policy


def short_name(policy: str, group: str) -> str:
    """``group seed k`` for a member named ``…seed<k>`` (a trial or run directory), else the
    policy name."""
    if policy == group:
        return policy
    match = re.search(r"seed(\d+)(?:/[^/]*)?$", policy)
    return f"{group} seed {match.group(1)}" if match else f"{group}: {policy}"


def compare(results: Sequence[EpisodeResult], reference: str = "analytic",
            groups: Mapping[str, str] | None = None) -> list[PolicyRow]:
    """A :class:`PolicyRow` per (policy, peg), the reference's first.

    Raises ``ValueError`` if the reference is missing on a peg, if two policies' episodes
    disagree on a seed (they were not run on the same episodes), or if one policy name has two
    different results for an episode (a repeated identical row, such as a baseline evaluated
    in two of the inputs, is fine).
    """
    groups = dict(groups or {})
    by_policy: dict[tuple[str, int], dict[tuple, EpisodeResult]] = {}
    seeds: dict[tuple, int] = {}
    for r in results:
        key = _episode_key(r)
        if seeds.setdefault(key, r.seed) != r.seed:
            raise ValueError(f"episode (peg {r.peg_mm}, {r.dx_mm}, {r.dy_mm} mm, trial {r.trial}) "
                             f"has seed {r.seed} for {r.policy!r} and {seeds[key]} for another "
                             "policy: the results were not run on the same episodes")
        episodes = by_policy.setdefault((r.policy, r.peg_mm), {})
        earlier = episodes.get(key)
        if earlier is not None and _outcome(earlier) != _outcome(r):
            raise ValueError(f"policy {r.policy!r} has two different results for episode (peg "
                             f"{r.peg_mm}, {r.dx_mm}, {r.dy_mm} mm, trial {r.trial}): two "
                             "inputs name different runs alike (e.g. one model evaluated with "
                             "other env kwargs); compare them in separate calls")
        episodes[key] = r
    rows = []
    pegs = sorted({peg for _, peg in by_policy})
    for peg in pegs:
        ref = by_policy.get((reference, peg))
        if ref is None:
            raise ValueError(f"reference policy {reference!r} has no episodes on the {peg} mm "
                             f"peg; policies there: "
                             f"{sorted(p for p, g in by_policy if g == peg)}")
        names = [reference, *sorted(p for p, g in by_policy if g == peg and p != reference)]
        for name in names:
            episodes = by_policy[(name, peg)]
            both = [k for k in episodes if k in ref and episodes[k].success and ref[k].success]
            time = float(np.mean([episodes[k].insertion_time_s for k in both])) if both \
                else math.nan
            ref_time = float(np.mean([ref[k].insertion_time_s for k in both])) if both \
                else math.nan
            peaks = np.array([e.max_force_n for e in episodes.values()], dtype=float)
            mine = np.array([episodes[k].max_force_n for k in both], dtype=float)
            theirs = np.array([ref[k].max_force_n for k in both], dtype=float)
            rows.append(PolicyRow(
                policy=name, group=group_of(name, groups), peg_mm=peg,
                inserted=sum(e.success for e in episodes.values()), episodes=len(episodes),
                paired=len(both), time_s=time, reference_time_s=ref_time,
                time_ratio=time / ref_time if both else math.nan,
                peak_median_n=float(np.median(peaks)), peak_p95_n=float(np.percentile(peaks, 95)),
                peak_max_n=float(peaks.max()),
                paired_peak_median_n=_quantile(mine, 50), paired_peak_p95_n=_quantile(mine, 95),
                reference_paired_peak_median_n=_quantile(theirs, 50),
                reference_paired_peak_p95_n=_quantile(theirs, 95)))
    return rows


def pool_episode_sets(sets: Sequence[Sequence[EpisodeResult]]) -> list[EpisodeResult]:
    """Several sets of episodes as one, for :func:`compare`.

    Each set is the results of evaluations run with one ``--seed`` (the same grid and trials,
    other episodes). Set k's trial t becomes trial k × trials + t (trials: the most of any set),
    so the sets' episodes stay distinct. Only the policies evaluated in every set are kept.
    Raises ``ValueError`` for no sets, an empty set, or two sets that share an episode seed
    (the same ``--seed`` given twice would count its episodes twice).
    """
    if not sets or not all(sets):
        raise ValueError("pooling needs one or more sets, each with results")
    seeds = [{r.seed for r in results} for results in sets]
    for k, mine in enumerate(seeds):
        for j in range(k):
            if mine & seeds[j]:
                raise ValueError(f"sets {j} and {k} share episode seeds (e.g. "
                                 f"{min(mine & seeds[j])}): the same episodes given twice")
    trials = 1 + max(r.trial for results in sets for r in results)
    everywhere = set.intersection(*({r.policy for r in results} for results in sets))
    return [dataclasses.replace(r, trial=k * trials + r.trial)
            for k, results in enumerate(sets) for r in results if r.policy in everywhere]


def _quantile(values: np.ndarray, percent: float) -> float:
    """``np.percentile`` of the values, NaN for none."""
    return float(np.percentile(values, percent)) if values.size else math.nan


def _ci_end(value: tuple[float, float], side: int) -> float:
    """The CI's lower (``side`` −1) or upper (+1) end; the mean for a single member."""
    mean, half = value
    return mean + side * (0.0 if math.isnan(half) else half)


def group_rows(rows: Sequence[PolicyRow], reference: str = "analytic") -> list[GroupRow]:
    """A :class:`GroupRow` per (group, peg) other than the reference's."""
    refs = {r.peg_mm: r for r in rows if r.policy == reference}
    out = []
    for key in dict.fromkeys((r.group, r.peg_mm) for r in rows if r.policy != reference):
        members = [r for r in rows if (r.group, r.peg_mm) == key and r.policy != reference]
        ref = refs[key[1]]
        success = mean_ci([m.success_rate for m in members])
        ratios = [m.time_ratio for m in members if not math.isnan(m.time_ratio)]
        time = mean_ci(ratios) if ratios else (math.nan, math.nan)
        p95 = mean_ci([m.peak_p95_n for m in members])
        paired = [m.paired_peak_p95_ratio for m in members if m.paired]
        out.append(GroupRow(
            group=key[0], peg_mm=key[1], members=len(members), success_rate=success,
            time_ratio=time, peak_p95_n=p95,
            paired_peak_p95_ratio=mean_ci(paired) if paired else (math.nan, math.nan),
            reference_success_rate=ref.success_rate,
            reference_peak_p95_n=ref.peak_p95_n,
            meets_success=_ci_end(success, -1) >= ref.success_rate,
            meets_time=len(ratios) == len(members) and _ci_end(time, +1) <= FASTER_BY,
            meets_peak=_ci_end(p95, +1) <= ref.peak_p95_n))
    return out


def number_or_dash(value: float, digits: int) -> str:
    """``value`` at ``digits`` decimals, ``—`` when it is NaN."""
    return "—" if math.isnan(value) else f"{value:.{digits}f}"


def group_cells(g: GroupRow) -> str:
    """A group table's cells from the success rate to the goal's marks (mean ± CI half-width,
    the reference's values in brackets), as both comparison commands print them."""
    marks = " / ".join("yes" if ok else "no" for ok in (g.meets_success, g.meets_time,
                                                        g.meets_peak))
    return (f"{format_mean_ci(g.success_rate, 2)} (vs {g.reference_success_rate:.2f}) | "
            f"{format_mean_ci(g.time_ratio, 2)} | {format_mean_ci(g.peak_p95_n, 0)} "
            f"(vs {g.reference_peak_p95_n:.0f}) | {marks}")


def peak_cells(r: PolicyRow) -> str:
    """``median / p95 / max`` of the row's peaks over all its episodes [N]."""
    return f"{r.peak_median_n:.0f} / {r.peak_p95_n:.0f} / {r.peak_max_n:.0f}"


def outcome_cells(r: PolicyRow, reference: str = "analytic") -> str:
    """``inserted/episodes | time ratio (paired) | peaks``, the ratio ``—`` for the reference:
    the compact row of the budget and frontier tables."""
    ratio = "—" if r.policy == reference else f"{number_or_dash(r.time_ratio, 2)} ({r.paired})"
    return f"{r.inserted}/{r.episodes} | {ratio} | {peak_cells(r)}"


def paired_peaks(r: PolicyRow, reference: str = "analytic") -> str:
    """``median / p95 vs median / p95`` of the peaks on the paired episodes, ``—`` for the
    reference itself or without paired episodes."""
    if r.policy == reference or not r.paired:
        return "—"
    return (f"{r.paired_peak_median_n:.0f} / {r.paired_peak_p95_n:.0f} vs "
            f"{r.reference_paired_peak_median_n:.0f} / {r.reference_paired_peak_p95_n:.0f}")


def markdown(rows: Sequence[PolicyRow], groups: Sequence[GroupRow],
             reference: str = "analytic") -> str:
    """The policy table per peg, then the group table with the goal."""
    lines = []
    for peg in sorted({r.peg_mm for r in rows}):
        lines += [f"### {peg} mm peg", "",
                  f"| policy | inserted | time where both insert [s] (vs {reference}) "
                  "| episodes | time ratio | peak median / p95 / max [N] "
                  f"| peak median / p95 where both insert [N] (vs {reference}) |",
                  "|---|---|---|---|---|---|---|"]
        for r in (r for r in rows if r.peg_mm == peg):
            times = ("—" if r.policy == reference else
                     f"{number_or_dash(r.time_s, 2)} vs {number_or_dash(r.reference_time_s, 2)}")
            lines.append(
                f"| {short_name(r.policy, r.group)} | {r.inserted}/{r.episodes} | {times} | "
                f"{r.paired if r.policy != reference else '—'} | "
                f"{'—' if r.policy == reference else number_or_dash(r.time_ratio, 2)} | "
                f"{peak_cells(r)} | {paired_peaks(r, reference)} |")
        lines.append("")
    if groups:
        lines += ["### Over each group's members (mean ± 95 % CI half-width)", "",
                  "| group | peg | members | success rate | time ratio | p95 peak [N] | goal: "
                  f"success ≥ {reference} / time ≤ {FASTER_BY} / p95 ≤ {reference} "
                  f"| p95 peak where both insert, over {reference}'s |",
                  "|---|---|---|---|---|---|---|---|"]
        for g in groups:
            lines.append(f"| {g.group} | {g.peg_mm} mm | {g.members} | {group_cells(g)} | "
                         f"{format_mean_ci(g.paired_peak_p95_ratio, 2)} |")
        lines += ["", "The goal is judged on the CI's unfavourable end (the lower end of the "
                  "success rate, the upper ends of the time ratio and the p95 peak)."]
    return "\n".join(lines) + "\n"


def plot(rows: Sequence[PolicyRow], path: Path, reference: str = "analytic") -> Path:
    """Success rate against p95 peak force per policy, a panel per peg, the reference's lines."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pegs = sorted({r.peg_mm for r in rows})
    fig, axes = plt.subplots(1, len(pegs), figsize=(5.5 * len(pegs), 4.2), squeeze=False)
    colours: dict[str, str] = {}
    palette = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, peg in zip(axes[0], pegs, strict=True):
        for r in (r for r in rows if r.peg_mm == peg):
            colour = colours.setdefault(r.group, palette[len(colours) % len(palette)])
            ax.scatter(r.peak_p95_n, r.success_rate, color=colour, s=50,
                       marker="*" if r.policy == reference else "o", zorder=3,
                       label=(label if (label := legend_label(r.group))
                              not in ax.get_legend_handles_labels()[1] else None))
            if r.policy == reference:
                ax.axhline(r.success_rate, color=colour, lw=0.8, ls="--")
                ax.axvline(r.peak_p95_n, color=colour, lw=0.8, ls="--")
        ax.set_xlabel("p95 peak force over the episodes [N]")
        ax.set_ylabel("success rate")
        ax.set_title(f"{peg} mm peg (better: up and left)")
        ax.set_ylim(-0.03, 1.03)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def add_comparison_arguments(parser: argparse.ArgumentParser) -> None:
    """``--reference``, ``--group NAME=PATTERN`` (repeatable; :func:`parse_groups`) and
    ``--out``, shared with :mod:`pih_gym.experiments.budget_response`."""
    parser.add_argument("--reference", default="analytic", help="the policy compared against")
    parser.add_argument("--group", action="append", default=[], metavar="NAME=PATTERN",
                        help="policies whose name matches PATTERN (fnmatch) form group NAME")
    parser.add_argument("--out", type=Path, required=True)


def parse_groups(parser: argparse.ArgumentParser, items: Sequence[str]) -> dict[str, str]:
    """``--group NAME=PATTERN`` items as ``{NAME: PATTERN}`` (a malformed one: ``parser.error``)."""
    groups = {}
    for item in items:
        name, sep, pattern = item.partition("=")
        if not sep or not name or not pattern:
            parser.error(f"--group must be NAME=PATTERN, got {item!r}")
        groups[name] = pattern
    return groups


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m pih_gym.experiments.protocol_comparison",
        description=__doc__.split("\n\n")[0])
    parser.add_argument("results", nargs="*", type=Path, help="results.csv of pih-gym evaluate")
    parser.add_argument("--set", nargs="+", type=Path, action="append", default=[],
                        metavar="RESULTS.csv", dest="sets",
                        help="the results.csv of one --seed; repeat per seed to compare over "
                        "the sets pooled (instead of the positional RESULTS.csv)")
    add_comparison_arguments(parser)
    args = parser.parse_args(argv)
    groups = parse_groups(parser, args.group)
    if bool(args.results) == bool(args.sets):
        parser.error("give either RESULTS.csv files or one --set per seed, not "
                     f"{'both' if args.results else 'neither'}")
    sets = []
    for paths in args.sets or [args.results]:
        results = []
        for path in paths:
            if not path.is_file():
                parser.error(f"no results file {str(path)!r}")
            results += read_results_csv(path)
        sets.append(results)
    try:
        results = pool_episode_sets(sets) if args.sets else sets[0]
        rows = compare(results, args.reference, groups)
    except ValueError as error:
        parser.error(str(error))
    summary = group_rows(rows, args.reference)
    args.out.mkdir(parents=True, exist_ok=True)
    text = markdown(rows, summary, args.reference)
    (args.out / "comparison.md").write_text(text)
    (args.out / "comparison.json").write_text(json.dumps(
        {"reference": args.reference,
         "inputs": [str(p) for p in args.results] if args.results else None,
         "sets": [[str(p) for p in paths] for paths in args.sets] or None,
         "groups": groups,
         "policies": [{**asdict(r), "paired_peak_p95_ratio": r.paired_peak_p95_ratio}
                      for r in rows],
         "group_rows": [{**asdict(g), "meets_goal": g.meets_goal} for g in summary]},
        indent=2, default=float))
    plot(rows, args.out / "comparison.png", args.reference)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
