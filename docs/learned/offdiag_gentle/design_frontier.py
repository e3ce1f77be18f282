"""The analytic design's own trade-off between insertion time and peak force, with the learned
policies beside it, on the paper protocol (the same episodes for every policy).

The design has one parameter, the offset δ_set it is designed for (eq. (delta_set)); its cross
terms grow with it (k_xβ = −1687 / −2292 / −3006 / −3859 N/rad at 4 / 5 / 6 / 7 mm for the
20 mm peg), and so does the cross compliance: the same measured moment commands a larger
lateral displacement, so the peg drifts faster. Evaluated as ``analytic:delta_set_mm=D``
(``pih-gym evaluate``), the designs form a line in (per-insertion p95 peak, time ratio) and in
(per-insertion p95 peak, success rate). The peak axis is the p95 [N] of the episode peaks of
the episodes a policy inserts (:func:`pih_gym.evaluation.statistics.inserted_peaks`), not of
all its episodes, which would charge a policy for every insertion it adds (a failure slides at
low force). The time ratio is the issue's: the mean insertion time over the episodes both a
policy and ``analytic`` (δ_set = 5 mm) insert, over ``analytic``'s on the same episodes. Every
point carries its bootstrap 95 % CI on both axes (:func:`frontier_points`; one row is one
policy or training seed, so only its episodes are resampled, paired with the reference's for
the time ratio), drawn where it is defined: not for the reference's own time ratio (1 by
definition), nor where fewer than half the replicates have a value. A policy that meets the
round-2 goal on its point estimates lies in the shaded box: a time ratio of at most 0.8 and a
per-insertion p95 no higher than the paper's design's (the comparison tables judge the goal
on the CIs' ends).

    D=docs/learned/offdiag_gentle; P=$D/paper_protocol_20mm
    python $D/design_frontier.py $D/design_frontier/paper_protocol_20mm/results.csv \
        $P/recheck/results.csv $P/impacts_seed{0,1,2}_fmax150/results.csv \
        $P/impacts_x3_seed{0,1,2}_fmax150/results.csv $P/slide_seed{0,1,2}_fmax150/results.csv \
        --group "impacts=impacts_seed*" --group "impacts_x3=impacts_x3_seed*" \
        --group "slide=slide_seed*" --out $D/design_frontier/frontier_20mm

writes ``OUT.md`` (a row per design and per policy) and ``OUT.png``; no simulation.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pih_gym.evaluation.grid import EpisodeResult
from pih_gym.evaluation.report import read_results_csv
from pih_gym.evaluation.statistics import (
    RatioEstimate,
    bootstrap_statistic,
    hierarchical_bootstrap_ratio,
)
from pih_gym.experiments.protocol_comparison import (
    FASTER_BY,
    PolicyRow,
    compare,
    outcome_cells,
    parse_groups,
)
from pih_gym.policies import DEFAULT_DELTA_SET_M, is_baseline, parse_baseline

REFERENCE = "analytic"


def delta_set_mm(policy: str) -> float | None:
    """δ_set [mm] of an analytic design's name, None for any other policy (the scheduled
    design, ``analytic:scheduled…``, is another policy, not a point of the δ_set family)."""
    if not is_baseline(policy) or policy.split(":", 1)[-1].startswith("scheduled"):
        return None
    base, kwargs = parse_baseline(policy)
    return 1e3 * kwargs.get("delta_set_m", DEFAULT_DELTA_SET_M) if base == REFERENCE else None


@dataclass(frozen=True)
class FrontierPoint:
    """One policy (or training seed) on one peg as the figure draws it: each value a
    :class:`~pih_gym.evaluation.statistics.RatioEstimate`, ``point`` and its 95 % CI ends
    ``low``, ``high`` (NaN where no CI is defined)."""

    row: PolicyRow
    peak: RatioEstimate
    """The per-insertion p95 peak [N]: the p95 of the episode peaks of the episodes the policy
    inserts, in [0, ∞); NaN if it inserts none."""
    time: RatioEstimate
    """The time ratio where both insert (the policy's mean insertion time over the reference's,
    dimensionless, in (0, ∞)); 1 without a CI for the reference itself."""
    success: RatioEstimate
    """The success rate, the share of its episodes inserted, in [0, 1]."""


def _episodes(results: Sequence[EpisodeResult], policy: str, peg: int
              ) -> dict[tuple[float, float, int], EpisodeResult]:
    return {(r.dx_mm, r.dy_mm, r.trial): r for r in results
            if r.policy == policy and r.peg_mm == peg}


def frontier_point(results: Sequence[EpisodeResult], row: PolicyRow, *,
                   seed: int = 0) -> FrontierPoint:
    """The figure's values of ``row`` (one of :func:`compare`'s rows of ``results``) with
    their bootstrap 95 % CIs (:data:`~pih_gym.evaluation.statistics.REPLICATES` replicates,
    the bootstrap's random seed ``seed``, default 0): the per-insertion p95 peak and the success
    rate by :func:`~pih_gym.evaluation.statistics.bootstrap_statistic` over the row's episodes;
    the time ratio by :func:`~pih_gym.evaluation.statistics.hierarchical_bootstrap_ratio` on
    the episodes both the row's policy and :data:`REFERENCE` insert, those episodes resampled
    paired."""
    mine = _episodes(results, row.policy, row.peg_mm)
    keys = sorted(mine)
    peaks = [mine[k].max_force_n if mine[k].success else math.nan for k in keys]
    successes = [float(mine[k].success) for k in keys]
    if row.policy == REFERENCE:
        time = RatioEstimate(1.0, math.nan, math.nan, 1, len(keys), 0, seeds_resampled=False)
    else:
        ref = _episodes(results, REFERENCE, row.peg_mm)
        shared = [k for k in keys if k in ref]

        def both(episodes, k):
            return episodes[k].insertion_time_s if mine[k].success and ref[k].success \
                else math.nan

        time = hierarchical_bootstrap_ratio(np.array([[both(mine, k) for k in shared]]),
                                            np.array([both(ref, k) for k in shared]), "mean",
                                            resample_seeds=False, seed=seed)
    return FrontierPoint(row=row, peak=bootstrap_statistic(peaks, "p95", seed=seed),
                         time=time, success=bootstrap_statistic(successes, "mean", seed=seed))


def frontier_points(results: Sequence[EpisodeResult], rows: Sequence[PolicyRow], *,
                    seed: int = 0) -> list[FrontierPoint]:
    """:func:`frontier_point` of every row, in the rows' order."""
    return [frontier_point(results, r, seed=seed) for r in rows]


def designs_and_others(points: Sequence[FrontierPoint], peg: int
                       ) -> tuple[list[FrontierPoint], list[FrontierPoint]]:
    """The peg's analytic designs by δ_set, and its other policies in their order."""
    mine = [p for p in points if p.row.peg_mm == peg]
    designs = sorted((p for p in mine if delta_set_mm(p.row.policy)),
                     key=lambda p: delta_set_mm(p.row.policy))
    return designs, [p for p in mine if delta_set_mm(p.row.policy) is None]


def markdown(points: Sequence[FrontierPoint]) -> str:
    lines = []
    for peg in sorted({p.row.peg_mm for p in points}):
        designs, learned = designs_and_others(points, peg)
        lines += [f"## {peg} mm peg", "",
                  "| policy | δ_set [mm] | inserted | time ratio (paired episodes) | "
                  "peak median / p95 / max [N] | per-insertion p95 [N] (95 % CI) | "
                  "time ratio (95 % CI) | success rate (95 % CI) |",
                  "|---|---|---|---|---|---|---|---|"]
        for p in [*designs, *learned]:
            d = delta_set_mm(p.row.policy)
            lines.append(f"| {p.row.policy} | {'—' if d is None else f'{d:g}'} | "
                         f"{outcome_cells(p.row, REFERENCE)} | {p.peak.format(0)} | "
                         f"{p.time.format(2)} | {p.success.format(2)} |")
        lines.append("")
    lines.append("The figure's axes are the last three columns: the per-insertion p95 (over the "
                 "episodes a policy inserts), the time ratio where both insert and the success "
                 "rate, each with its bootstrap 95 % CI over the episodes (2000 replicates, "
                 "percentile intervals; the time ratio's paired with the reference's episodes). "
                 "The all-episode p95 is in the peak column only.")
    return "\n".join(lines) + "\n"


def _error(estimate: RatioEstimate) -> list[list[float]] | None:
    """Matplotlib's asymmetric error of ``estimate``, None where its CI is not defined."""
    if math.isnan(estimate.low) or math.isnan(estimate.high):
        return None
    return [[estimate.point - estimate.low], [estimate.high - estimate.point]]


def _draw(ax, p: FrontierPoint, value: str, **style) -> None:
    """One point of ``p`` at (per-insertion p95, ``value``) with its CIs as error bars."""
    y = getattr(p, value)
    if math.isnan(p.peak.point) or math.isnan(y.point):
        return
    ax.errorbar([p.peak.point], [y.point], xerr=_error(p.peak), yerr=_error(y), fmt="o",
                elinewidth=0.8, capsize=2, **style)


def figure(points: Sequence[FrontierPoint]):
    """Per peg: the time ratio and the success rate against the per-insertion p95 peak, with
    95 % CIs on both axes; the designs as a line. Returns the matplotlib figure."""
    from pih_gym.plots import legend_label, pyplot

    plt = pyplot()
    pegs = sorted({p.row.peg_mm for p in points})
    fig, axes = plt.subplots(2, len(pegs), figsize=(5.8 * len(pegs), 8.0), squeeze=False)
    palette = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for column, peg in enumerate(pegs):
        designs, learned = designs_and_others(points, peg)
        reference = next(p for p in designs if p.row.policy == REFERENCE)
        panels = ((axes[0, column], "time", "time ratio where both insert (vs δ_set = 5 mm)"),
                  (axes[1, column], "success", "success rate"))
        for ax, value, label in panels:
            drawn = [p for p in designs if not math.isnan(p.peak.point)]
            xs, ys = [p.peak.point for p in drawn], [getattr(p, value).point for p in drawn]
            ax.plot(xs, ys, "k-", lw=1.2, zorder=2, label="analytic design at δ_set [mm]")
            for x, y, p in zip(xs, ys, drawn, strict=True):
                _draw(ax, p, value, color="k", ms=4, zorder=3)
                ax.annotate(f"{delta_set_mm(p.row.policy):g}", (x, y), textcoords="offset points",
                            xytext=(4, 4), fontsize=8)
            colours: dict[str, str] = {}
            for p in learned:
                colour = colours.setdefault(p.row.group, palette[len(colours) % len(palette)])
                name = legend_label(p.row.group)
                _draw(ax, p, value, color=colour, ms=5, zorder=3, alpha=0.85,
                      label=name if name not in ax.get_legend_handles_labels()[1] else None)
            ax.axvline(reference.peak.point, color="grey", lw=0.8, ls="--")
            if value == "time":
                ax.axhline(FASTER_BY, color="grey", lw=0.8, ls="--")
                ax.fill_between([0.0, reference.peak.point], 0.0, FASTER_BY, color="tab:green",
                                alpha=0.12,
                                label="the goal: 20 % faster, per-insertion p95 no higher")
                ax.set_ylim(0.0, 1.6)
            else:
                ax.axhline(reference.success.point, color="grey", lw=0.8, ls="--")
                ax.set_ylim(-0.03, 1.03)
            ax.set_xlim(left=0.0)
            ax.set_xlabel("per-insertion p95 peak force (inserted episodes) [N]")
            ax.set_ylabel(label)
            ax.set_title(f"{peg} mm peg (bars: 95 % CIs)")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def plot(points: Sequence[FrontierPoint], path: Path) -> Path:
    """:func:`figure` saved to ``path`` (PNG, 120 dpi)."""
    from pih_gym.plots import pyplot

    fig = figure(points)
    fig.savefig(path, dpi=120)
    pyplot().close(fig)
    return path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results", nargs="+", type=Path, help="results.csv of pih-gym evaluate")
    parser.add_argument("--group", action="append", default=[], metavar="NAME=PATTERN")
    parser.add_argument("--out", type=Path, required=True, help="OUT.md and OUT.png")
    args = parser.parse_args()
    results = [r for path in args.results for r in read_results_csv(path)]
    points = frontier_points(results, compare(results, REFERENCE,
                                              parse_groups(parser, args.group)))
    text = markdown(points)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.with_suffix(".md").write_text(text)
    plot(points, args.out.with_suffix(".png"))
    print(text)


if __name__ == "__main__":
    main()
