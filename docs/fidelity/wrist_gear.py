"""What the wrist gears' compliance and lost motion do to the rocking of the analytic design
on v1: the 5√2 mm diagonal traced with rigid gears (v1), with ``parts.md``'s K1 alone (damping
ratio 0.05 and 0.1), with K1 and 1 arcmin of lost motion at a slip torque of 0.48 N·m and of 0
(free play), and with the range's softest K1 (0.34 × 10⁴ N·m/rad) and free play, the most the
gears can give; both pegs, μ = 0.1, 60 s, the same episode seed.

    for peg in 20 30; do for s in baseline wrist_gear_k1 wrist_gear_k1_zeta0.1 \\
        wrist_gear_lost_motion_slip0.48 wrist_gear_lost_motion_slip0 wrist_gear_soft_free_play; do
      python docs/fidelity/trace.py --peg $peg --offset -5 -5 --mu 0.1 --env-version 1 \\
          --suspect $s --out docs/fidelity/traces --raw /tmp/diag_traces
    done; done
    python docs/fidelity/wrist_gear.py [--raw /tmp/diag_traces]

writes ``wrist_gear.md`` (one row per trace, from the summaries in ``traces/``) and
``wrist_gear.png`` (from the per-tick records in ``--raw``: lateral error, tilt toward the
hole, and the tilt against the admittance's commanded rotation, where the gears' twist shows).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from diagonal_traces import write

RUNS = (("baseline", "rigid (v1)"), ("wrist_gear_k1", "K1"),
        ("wrist_gear_k1_zeta0.1", "K1, ζ 0.1"),
        ("wrist_gear_lost_motion_slip0.48", "K1 + 1′ lost motion, τ_s 0.48 N·m"),
        ("wrist_gear_lost_motion_slip0", "K1 + 1′ lost motion, free play"),
        ("wrist_gear_soft_free_play", "softest K1 (0.34e4) + 1′, free play"))


def tilt_against_command(rec, c, u, theta_d):
    """The tilt toward the hole minus the admittance's rotation about the same axis [rad]."""
    return theta_d - (rec[:, c["dX_ry"]] * u[:, 0] - rec[:, c["dX_rx"]] * u[:, 1])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--raw", default="/tmp/diag_traces")
    args = parser.parse_args(argv)
    write("wrist_gear", "Wrist gear compliance and lost motion on v1: the 5√2 mm diagonal "
          "traced", RUNS, "wrist gears", Path(args.raw), "",
          "tilt − admittance rotation, toward the hole [mrad]", tilt_against_command)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
