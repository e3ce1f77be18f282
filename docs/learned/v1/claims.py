"""Two numbers of ``README.md`` (and ``docs/guide/results.md``) recomputed from the committed
held-out results, ``held_out/seed{1,2}`` (the paper protocol, 9 locations × 5 trials, 60 s;
the two sets pooled as ``pih_gym.experiments.protocol_comparison`` pools them, 90 episodes per
policy and peg):

1. **How many times as often** each learned group inserts as the design (``analytic``,
   δ_set = 5 mm): the group's success rate pooled over its three training seeds over the
   design's on the same episodes, with the paired hierarchical bootstrap 95 % CI (seeds ×
   episodes, :func:`pih_gym.evaluation.statistics.hierarchical_bootstrap_ratio`, statistic
   ``mean`` of the 0/1 success).
2. **How often the designs insert within 15 s** (the training horizon) off the diagonals: the
   paper grid's centre and four axis locations (|dx| and |dy| not both 5 mm; 50 episodes per
   design and peg), inserted with ``insertion_time_s`` ≤ 15 s, beside the same episodes'
   insertions within the protocol's 60 s, and the diagonals' insertions within 60 s.

    python docs/learned/v1/claims.py            # writes docs/learned/v1/claims.md

Reads only the CSVs; no simulation.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

from pih_gym.evaluation.report import read_results_csv
from pih_gym.evaluation.statistics import hierarchical_bootstrap_ratio
from pih_gym.experiments.protocol_comparison import pool_episode_sets

HERE = Path(__file__).resolve().parent
SETS = (1, 2)
"""The held-out sets (``--seed`` of ``pih-gym evaluate``) the README's tables pool."""
REFERENCE = "analytic"
GROUPS = ("ppo_residual", "sac_residual")
SEEDS = (0, 1, 2)
"""Training seeds of each learned group."""
DESIGNS = ("analytic", "analytic:delta_set_mm=6", "analytic:delta_set_mm=7",
           "analytic:delta_set_mm=8")
"""The δ_set family from the paper's 5 mm design up (δ_set = 4 mm inserts less than it)."""
HORIZON_S = 15.0
"""The training episodes' horizon [s]."""


def load(root: Path = HERE / "held_out") -> list:
    """The pooled episodes of :data:`SETS` (baselines, the δ_set family, the residual runs)."""
    sets = []
    for s in SETS:
        paths = sorted((root / f"seed{s}").glob("*/results.csv"))
        sets.append([r for p in paths if "_d7_" not in p.parent.name
                     for r in read_results_csv(p)])
    return pool_episode_sets(sets)


def _by_episode(results, policy: str, peg: int) -> dict:
    return {(r.dx_mm, r.dy_mm, r.trial): r for r in results
            if r.policy == policy and r.peg_mm == peg}


def success_ratio(results, group: str, peg: int, *, seed: int = 0):
    """The group's pooled success rate over the design's on the same episodes, with its 95 %
    CI (a :class:`~pih_gym.evaluation.statistics.RatioEstimate`), and the insertion counts
    ``(group's, of episodes, design's, of episodes)``."""
    ref = _by_episode(results, REFERENCE, peg)
    runs = [_by_episode(results, f"{group}_{peg}mm_seed{s}", peg) for s in SEEDS]
    keys = sorted(set(ref).intersection(*runs))
    mine = np.array([[float(run[k].success) for k in keys] for run in runs])
    theirs = np.array([float(ref[k].success) for k in keys])
    estimate = hierarchical_bootstrap_ratio(mine, theirs, "mean", seed=seed)
    return estimate, (int(mine.sum()), mine.size, int(theirs.sum()), theirs.size)


def off_diagonal_counts(results, policy: str, peg: int) -> dict[str, int]:
    """Counts of ``policy`` on ``peg``: off-diagonal episodes, those inserted within
    :data:`HORIZON_S` and within the protocol's 60 s; diagonal episodes and those inserted."""
    episodes = _by_episode(results, policy, peg).values()
    off = [r for r in episodes if not (abs(r.dx_mm) == 5 and abs(r.dy_mm) == 5)]
    diagonal = [r for r in episodes if abs(r.dx_mm) == 5 and abs(r.dy_mm) == 5]
    return {"off": len(off),
            "off_15s": sum(bool(r.success) and not math.isnan(r.insertion_time_s)
                           and r.insertion_time_s <= HORIZON_S for r in off),
            "off_60s": sum(bool(r.success) for r in off),
            "diagonal": len(diagonal), "diagonal_inserted": sum(bool(r.success) for r in diagonal)}


def markdown(results) -> str:
    lines = ["# Two claims of README.md, recomputed", "",
             "`python docs/learned/v1/claims.py` (this file's generator) from "
             "`held_out/seed{1,2}`; see its docstring.", "",
             "## Insertions as often as the design (`analytic`), pooled over the three seeds", "",
             "| peg | group | inserted | design inserted | ratio of success rates (95 % CI) |",
             "|---|---|---|---|---|"]
    for peg in (20, 30):
        for group in GROUPS:
            estimate, (mine, n, theirs, m) = success_ratio(results, group, peg)
            lines.append(f"| {peg} mm | {group} | {mine}/{n} | {theirs}/{m} | "
                         f"{estimate.format()}× |")
    lines += ["", f"## The designs off the diagonals, within {HORIZON_S:g} s", "",
              "| peg | design | centre and axis: inserted ≤ 15 s | ≤ 60 s | "
              "diagonals inserted (60 s) |", "|---|---|---|---|---|"]
    for peg in (20, 30):
        for policy in DESIGNS:
            c = off_diagonal_counts(results, policy, peg)
            lines.append(f"| {peg} mm | `{policy}` | {c['off_15s']}/{c['off']} "
                         f"({100 * c['off_15s'] / c['off']:.0f} %) | {c['off_60s']}/{c['off']} | "
                         f"{c['diagonal_inserted']}/{c['diagonal']} |")
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=HERE / "claims.md",
                        help="markdown file to write (default: claims.md beside this script)")
    args = parser.parse_args()
    text = markdown(load())
    args.out.write_text(text)
    print(text)


if __name__ == "__main__":
    main()
