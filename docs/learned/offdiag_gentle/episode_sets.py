"""How much the paper protocol's figures move between independent sets of episodes.

Each ``--set`` is the ``results.csv`` files of ``pih-gym evaluate --grid paper --trials 5
--seed S`` runs with one seed S: the same 9 holes, 45 other episodes per seed (other sensor
noise). It prints, per set and
over the sets pooled (the policies evaluated in every set), each policy's row of
:func:`pih_gym.experiments.protocol_comparison.compare` against ``analytic`` (evaluated in every
set): inserted, time ratio on the episodes both insert, peak median / p95 / max. The pooling
is :func:`pih_gym.experiments.protocol_comparison.pool_episode_sets`; ``python -m
pih_gym.experiments.protocol_comparison --set … --set …`` gives the pooled comparison with
groups and a figure.

    D=docs/learned/offdiag_gentle; F=$D/design_frontier
    python $D/episode_sets.py --set $F/paper_protocol_20mm/results.csv \\
        $D/paper_protocol_20mm/recheck/results.csv \\
        --set $F/paper_protocol_20mm_seed1/results.csv $F/shipped_seed1/results.csv \\
        --set $F/paper_protocol_20mm_seed2/results.csv $F/shipped_seed2/results.csv \\
        > $F/episode_sets_20mm.md
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from pih_gym.evaluation.report import read_results_csv
from pih_gym.experiments.protocol_comparison import (
    compare,
    outcome_cells,
    pool_episode_sets,
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--set", nargs="+", type=Path, action="append", required=True,
                        metavar="RESULTS.csv", help="the results of one --seed (repeat per seed)")
    args = parser.parse_args()
    sets = [[r for path in paths for r in read_results_csv(path)] for paths in args.set]
    lines = ["| episodes | policy | inserted | time ratio (episodes both insert) | "
             "peak median / p95 / max [N] |", "|---|---|---|---|---|"]
    for paths, results in zip(args.set, sets, strict=True):
        command = paths[0].parent / "command.json"
        seed = json.loads(command.read_text())["seed"] if command.is_file() else "?"
        label = f"`--seed {seed}`"
        lines += [f"| {label} | {r.policy} | {outcome_cells(r)} |" for r in compare(results)]
    lines += [f"| the {len(sets)} sets pooled | {r.policy} | {outcome_cells(r)} |"
              for r in compare(pool_episode_sets(sets))]
    print("\n".join(lines))


if __name__ == "__main__":
    main()
