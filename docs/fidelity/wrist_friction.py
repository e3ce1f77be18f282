"""What the wrist gears' Coulomb friction does to the rocking of the analytic design on v1:
the 5√2 mm diagonal traced with joints 4–6 at the arm's 0.05 N·m and at ``parts.md``'s three
sourced values (0.3, 1.0, 3.3 N·m), both pegs, μ = 0.1, 60 s, the same episode seed.

    for peg in 20 30; do for s in baseline wrist_gear_friction_0.3 wrist_gear_friction_1 \\
        wrist_gear_friction_3.3; do
      python docs/fidelity/trace.py --peg $peg --offset -5 -5 --mu 0.1 --env-version 1 \\
          --suspect $s --out docs/fidelity/traces --raw /tmp/diag_traces
    done; done
    python docs/fidelity/wrist_friction.py [--raw /tmp/diag_traces]

writes ``wrist_friction.md`` (one row per trace, from the summaries in ``traces/``) and
``wrist_friction.png`` (from the per-tick records in ``--raw``: lateral error, tilt toward the
hole, joint 4–6 following error).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from diagonal_traces import write

RUNS = (("baseline", "0.05 (v1)"), ("wrist_gear_friction_0.3", "0.3"),
        ("wrist_gear_friction_1", "1.0"), ("wrist_gear_friction_3.3", "3.3"))


def wrist_following_error(rec, c, u, theta_d):
    return np.abs(rec[:, [c[f"qerr{j}"] for j in (3, 4, 5)]]).max(axis=1)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--raw", default="/tmp/diag_traces")
    args = parser.parse_args(argv)
    write("wrist_friction", "Wrist gear friction on v1: the 5√2 mm diagonal traced", RUNS,
          "wrist friction [N·m]", Path(args.raw), " N·m", "joints 4–6 |q_cmd − q| max [mrad]",
          wrist_following_error)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
