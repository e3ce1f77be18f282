"""``pih-gym`` command line: sub-commands for the package's experiments."""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any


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


def parse_env_kwargs(items: Sequence[str] | None) -> dict[str, Any]:
    """``k=v`` pairs → dict; each value parsed as JSON when it parses (numbers, booleans,
    ``null``, lists → tuples), else kept as a string. No ``eval``."""
    kwargs: dict[str, Any] = {}
    for item in items or ():
        key, sep, text = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise ValueError(f"--env-kwargs entries must be key=value, got {item!r}")
        try:
            value = json.loads(text)
        except json.JSONDecodeError:
            value = text
        kwargs[key] = _tuples(value)
    return kwargs


def _tuples(value: Any) -> Any:
    if isinstance(value, list):
        return tuple(_tuples(v) for v in value)
    return value


def _evaluate(args: argparse.Namespace) -> int:
    import pih_gym
    from pih_gym.evaluation import evaluate, summary_tables, write_outputs

    env_kwargs = parse_env_kwargs(args.env_kwargs)
    out = Path(args.out)
    results = evaluate(args.policy, pegs=args.peg, grid=args.grid, trials=args.trials,
                       seed=args.seed, env_kwargs=env_kwargs, workers=args.workers,
                       progress=not args.quiet)
    paths = write_outputs(results, out, title=f"Evaluation on the {args.grid} grid, "
                                              f"{args.trials} trials per location")
    command = {
        "argv": sys.argv,
        "version": pih_gym.__version__,
        "policies": [str(p) for p in args.policy],
        "pegs_mm": args.peg,
        "grid": args.grid,
        "trials": args.trials,
        "seed": args.seed,
        "workers": args.workers,
        "env_kwargs": env_kwargs,
        "configs": _resolved_configs(args.policy, args.peg, env_kwargs),
    }
    (out / "command.json").write_text(json.dumps(command, indent=1, default=str) + "\n")
    print()
    print(summary_tables(results), end="")
    print(f"\nwrote {len(paths) + 1} files to {out}/ (summary.md, results.csv, heat maps, "
          "episodes, command.json)")
    return 0


def _resolved_configs(policies: Sequence[str], pegs: Sequence[int],
                      env_kwargs: dict[str, Any]) -> dict[str, Any]:
    """The full env config of every (policy, peg), as written beside the results."""
    import gymnasium as gym

    from pih_gym.envs.config import PegInHoleConfig
    from pih_gym.evaluation import PEG_ENV_IDS, policy_label
    from pih_gym.policies import policy_env_kwargs

    configs = {}
    for policy in policies:
        kwargs = {**policy_env_kwargs(policy), **env_kwargs}
        for peg in pegs:
            spec = gym.spec(PEG_ENV_IDS[peg])
            config = PegInHoleConfig.from_kwargs(**{**spec.kwargs, **kwargs})
            configs[f"{policy_label(policy)}@{peg}mm"] = dataclasses.asdict(config)
    return configs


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

    from pih_gym.evaluation import GRIDS, PEG_ENV_IDS
    from pih_gym.policies import BASELINES

    evaluation = sub.add_parser(
        "evaluate",
        help="policies on the paper's grid of hole position errors (Sec. III-C): results.csv, "
             "summary.md, heat maps, one episode's time series",
    )
    evaluation.add_argument("--policy", nargs="+", default=["analytic", "rcc"],
                            metavar="NAME|MODEL.zip",
                            help=f"baselines ({', '.join(BASELINES)}) or saved SB3 models "
                                 "(default: analytic rcc)")
    evaluation.add_argument("--peg", type=int, nargs="+", default=[20, 30],
                            choices=sorted(PEG_ENV_IDS), help="peg diameters [mm]")
    evaluation.add_argument("--grid", default="paper", choices=sorted(GRIDS),
                            help="paper: {-5,0,5}^2 mm; dense: 11x11 over ±8 mm")
    evaluation.add_argument("--trials", type=int, default=5, help="episodes per location")
    evaluation.add_argument("--seed", type=int, default=0, help="base seed of the episodes")
    evaluation.add_argument("--workers", type=int, default=1, help="parallel processes")
    evaluation.add_argument("--out", required=True, help="output directory")
    evaluation.add_argument("--env-kwargs", nargs="+", default=None, metavar="KEY=VALUE",
                            help="env config overrides, values as JSON when they parse "
                                 "(e.g. friction=0.2 friction_range=[0.05,0.3])")
    evaluation.add_argument("--quiet", action="store_true", help="no progress line")
    evaluation.set_defaults(func=_evaluate)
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
