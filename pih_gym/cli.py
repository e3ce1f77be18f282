"""``pih-gym`` command line: sub-commands for the package's experiments."""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from collections.abc import Sequence
from pathlib import Path


def _reproduce_induction(args: argparse.Namespace) -> int:
    from pih_gym.config import ControllerConfig, JointControlConfig
    from pih_gym.experiments.induction import InductionConfig, reproduce_induction

    joint = JointControlConfig()
    if args.dob_cutoff_hz is not None:
        joint = dataclasses.replace(joint, filter_cutoff_hz=args.dob_cutoff_hz)
    config = InductionConfig(controller=ControllerConfig(joint=joint))
    if args.frictions is not None:
        config = dataclasses.replace(config, frictions=tuple(args.frictions))
    if args.duration is not None:
        config = dataclasses.replace(config, duration_s=args.duration)
    out = Path(args.out)
    runs = reproduce_induction(out, config, progress=True)
    (out / "command.json").write_text(json.dumps({"argv": sys.argv, "config": repr(config)}))
    print(f"\n{'matrix':8} {'kind':11} {'mu':>4} {'design':>8} {'response':>9} {'f_z':>7}")
    for run in runs:
        print(f"{run.matrix.name:8} {run.matrix.kind:11} {run.mu:4g} "
              f"{run.matrix.design_mm:6.1f}mm {run.response_mm:7.2f}mm {run.settled_fz_n:6.2f}N"
              + ("  DIVERGED" if run.diverged else ""))
    print(f"\nwrote {out / 'induction.csv'} and {out / 'induction.png'}")
    return 1 if any(run.diverged for run in runs) else 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="pih-gym", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    induction = sub.add_parser(
        "reproduce-induction",
        help="the paper's induction simulation (Sec. III-B): K_n20..K_n120 and K_d20, K_d30",
    )
    induction.add_argument("--out", required=True, help="output directory")
    induction.add_argument("--frictions", type=float, nargs="+", default=None,
                           help="friction coefficients (default: 0.4 0)")
    induction.add_argument("--duration", type=float, default=None,
                           help="simulated seconds per run (default 6)")
    induction.add_argument("--dob-cutoff-hz", type=float, default=None,
                           help="disturbance-observer cutoff g [Hz] (default: the config's)")
    induction.set_defaults(func=_reproduce_induction)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except (ValueError, FileNotFoundError) as exc:
        parser.exit(2, f"pih-gym: error: {exc}\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
