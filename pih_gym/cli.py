"""``pih-gym`` command line (also ``python -m pih_gym``): sub-commands for the package's
experiments.

Results (tables, summaries) go to stdout; progress and status (what was written where) go
through :mod:`logging` (logger ``pih_gym``) to stderr: ``-q`` leaves warnings only (and no
progress line), ``-qq`` errors only, ``-v`` adds debug messages. A sub-command that needs an
optional extra says which (``pip install 'pih-gym[EXTRA]'``) before it starts, exit status 2.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import logging
import re
import sys
import textwrap
from collections.abc import Sequence
from pathlib import Path
from typing import Any

logger = logging.getLogger("pih_gym.cli")

#: Sub-command → the optional modules it always needs (checked before it starts; a saved
#: model in ``evaluate`` or ``video`` needs the ``train`` extra too, found when it loads).
NEEDS: dict[str, tuple[str, ...]] = {
    "reproduce-induction": ("matplotlib",),
    "evaluate": ("matplotlib",),
    "train": ("torch", "stable_baselines3", "yaml"),
    "sweep": ("ray", "torch", "stable_baselines3", "yaml", "matplotlib"),
    "sweep-report": ("yaml", "matplotlib"),
    "curves": ("matplotlib",),
    "soak": (),
    "video": ("matplotlib", "imageio"),
    "horizon": ("matplotlib",),
    "bench": (),
}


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
    logger.info("wrote %s and %s", out / "induction.csv", out / "induction.png")
    return 1 if any(run.diverged for run in runs) else 0


_ASSIGNMENT = re.compile(r"^\s*([A-Za-z_][\w.]*)\s*[:=](.*)$", re.DOTALL)


def normalize_assignments(items: Sequence[str] | None, option: str) -> list[str] | None:
    """``key:value`` (rl-zoo3's spelling) or ``key=value`` pairs → ``key=value``: the key is a
    (dotted) name and the first ``:`` or ``=`` after it separates the value, so
    ``scene={"friction":0.2}`` and ``friction_range:[0.05,0.3]`` both keep their values whole.
    ``ValueError`` naming the option and the entry for anything else."""
    if items is None:
        return None
    out = []
    for item in items:
        match = _ASSIGNMENT.match(item)
        if match is None:
            raise ValueError(f"{option} entries must be key=value or key:value, got {item!r}")
        out.append(f"{match.group(1)}={match.group(2)}")
    return out


def parse_env_kwargs(items: Sequence[str] | None) -> dict[str, Any]:
    """``--env-kwargs k=v`` (or ``k:v``) pairs → env keyword arguments (JSON values, lists as
    tuples)."""
    from pih_gym.config import lists_to_tuples, parse_assignments

    pairs = normalize_assignments(items, "--env-kwargs")
    return {k: lists_to_tuples(v) for k, v in parse_assignments(pairs, "--env-kwargs").items()}


def _evaluate(args: argparse.Namespace) -> int:
    import pih_gym
    from pih_gym.evaluation import (
        check_output_dir,
        evaluate,
        summary_tables,
        with_horizon,
        write_outputs,
    )

    env_kwargs = with_horizon(parse_env_kwargs(args.env_kwargs), args.horizon)
    out = Path(args.out)
    if args.address is not None and not args.ray:
        raise ValueError(f"--address {args.address} needs --ray")
    check_output_dir(out, overwrite=args.overwrite)  # refused before any episode runs
    backend = "ray" if args.ray else "processes"
    workers = args.workers if args.workers is not None else (0 if args.ray else 1)
    results = evaluate(args.policy, pegs=args.peg, grid=args.grid, trials=args.trials,
                       seed=args.seed, env_kwargs=env_kwargs, workers=workers,
                       progress=_progress(args), backend=backend, ray_address=args.address,
                       any_peg=args.any_peg, env_version=args.env_version)
    horizon = env_kwargs["max_episode_s"]
    paths = write_outputs(results, out, title=f"Evaluation on the {args.grid} grid, "
                                              f"{args.trials} trials per location, "
                                              f"horizon {horizon:g} s",
                          overwrite=args.overwrite)  # deletes the earlier evaluation's files
    command = {
        "argv": sys.argv,
        "version": pih_gym.__version__,
        "policies": [str(p) for p in args.policy],
        "pegs_mm": args.peg,
        "grid": args.grid,
        "trials": args.trials,
        "horizon_s": horizon,
        "seed": args.seed,
        "workers": workers,
        "backend": backend,
        "ray_address": args.address,
        "env_kwargs": env_kwargs,
        "any_peg": args.any_peg,
        "env_ids": _env_ids(args.policy, args.peg, args.env_version),
        "configs": _resolved_configs(args.policy, args.peg, env_kwargs, args.env_version),
    }
    (out / "command.json").write_text(json.dumps(command, indent=1, default=str) + "\n")
    print(summary_tables(results), end="")
    logger.info("wrote %d files to %s/ (summary.md, results.csv, heat maps, episodes, "
                "command.json)", len(paths) + 1, out)
    return 0


def _env_ids(policies: Sequence[str], pegs: Sequence[int],
             version: int | None) -> dict[str, str]:
    """The env id every (policy, peg) runs on."""
    from pih_gym.envs.registry import env_id_for_peg
    from pih_gym.evaluation import policy_label
    from pih_gym.evaluation.episode import policy_env_version

    return {f"{policy_label(policy)}@{peg}mm": env_id_for_peg(
        peg, policy_env_version(policy, version)) for policy in policies for peg in pegs}


def _resolved_configs(policies: Sequence[str], pegs: Sequence[int],
                      env_kwargs: dict[str, Any], version: int | None = None) -> dict[str, Any]:
    """The full env config of every (policy, peg), as written beside the results."""
    from pih_gym.envs.registry import env_config, env_id_for_peg
    from pih_gym.evaluation import policy_label
    from pih_gym.evaluation.episode import policy_env_version
    from pih_gym.policies import policy_env_kwargs

    configs = {}
    for policy in policies:
        kwargs = {**policy_env_kwargs(policy), **env_kwargs}
        for peg in pegs:
            config = env_config(env_id_for_peg(peg, policy_env_version(policy, version)),
                                kwargs)
            configs[f"{policy_label(policy)}@{peg}mm"] = dataclasses.asdict(config)
    return configs


def _train(args: argparse.Namespace) -> int:
    from pih_gym.training.config import parse_overrides, resolve_config
    from pih_gym.training.run import resume_config, train

    env_kwargs = None if args.env_kwargs is None else parse_env_kwargs(args.env_kwargs)
    overrides = parse_overrides(args.params)
    verbose = 0 if args.quiet else 1
    progress = None if _progress(args) else False
    options: dict[str, Any] = {name: getattr(args, name) for name in
                               ("checkpoint_freq", "keep_checkpoints", "eval_freq", "layout",
                                "torch_threads")
                               if getattr(args, name) is not None}
    if args.resume is not None:
        run_dir = Path(args.resume)
        if args.out is not None and Path(args.out).resolve() != run_dir.resolve():
            raise ValueError(f"--resume continues {run_dir} in place; --out must be the same "
                             f"directory or omitted, got {args.out}")
        config = resume_config(run_dir, algo=args.algo, env_id=args.env, env_kwargs=env_kwargs,
                               n_envs=args.n_envs, seed=args.seed,
                               total_timesteps=args.total_timesteps,
                               hyperparams_file=args.hyperparams, overrides=overrides,
                               **options)
        run = {"config": config, "run_dir": run_dir, "resume": True}
    else:
        missing = [flag for flag, value in (("--algo", args.algo), ("--env", args.env),
                                            ("--out", args.out)) if value is None]
        if missing:
            raise ValueError(f"a new run needs {', '.join(missing)} (or --resume RUN_DIR)")
        config = resolve_config(args.algo, args.env, hyperparams_file=args.hyperparams,
                                overrides=overrides, env_kwargs=env_kwargs or {},
                                n_envs=args.n_envs, total_timesteps=args.total_timesteps,
                                seed=0 if args.seed is None else args.seed, **options)
        run = {"config": config, "run_dir": Path(args.out), "resume": False}
    try:
        result = train(**run, progress_bar=progress, verbose=verbose)
    except KeyboardInterrupt as exc:
        logger.error("pih-gym train: %s", exc or "interrupted")
        return 130
    print(result.summary())
    return 0


def _sweep(args: argparse.Namespace) -> int:
    from pih_gym.sweep.runner import SUMMARY_MARKDOWN, run_sweep
    from pih_gym.sweep.spec import load_sweep

    if args.address is not None and args.num_cpus is not None:
        raise ValueError("--num-cpus sizes the local Ray instance; with --address the cluster's "
                         "nodes declare their CPUs (ray start --num-cpus)")
    spec = load_sweep(args.sweep_file)
    outcome = run_sweep(spec, args.out, address=args.address, num_cpus=args.num_cpus,
                        argv=list(sys.argv), verbose=0 if args.quiet else 1)
    print((outcome.sweep_dir / SUMMARY_MARKDOWN).read_text(), end="")
    counts = ", ".join(f"{n} {s}" for s, n in outcome.counts().items() if n)
    logger.info("sweep %s: %s; summary in %s/sweep_summary.json", spec.name, counts,
                outcome.sweep_dir)
    if not outcome.ok:
        logger.warning("re-run the same command to run the failed and unfinished trials "
                       "(finished ones are skipped, interrupted ones continue from their newest "
                       "checkpoint)")
    return 0 if outcome.ok else 1


def _sweep_report(args: argparse.Namespace) -> int:
    from pih_gym.sweep.report import write_report

    paths = write_report(args.sweep_dir, args.out, baselines=not args.no_baselines)
    print(paths["markdown"].read_text(), end="")
    logger.info("wrote %s", ", ".join(str(p) for p in paths.values()))
    return 0


def _with_ray_hint(func: Any) -> Any:
    """A sub-command that may need Ray: without it, exit 2 with the install hint."""
    def run(args: argparse.Namespace) -> int:
        from pih_gym.execution import RayUnavailableError

        try:
            return func(args)
        except RayUnavailableError as exc:
            logger.error("pih-gym: error: %s", exc)
            return 2

    return run


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter, argparse.RawDescriptionHelpFormatter):
    """Every option's default in ``--help`` (``argparse.ArgumentDefaultsHelpFormatter``), except
    where there is none to show: a ``None`` default (the help says what applies instead) and an
    off flag; descriptions keep their line breaks."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        if action.default is None or action.default is False:
            return action.help
        return super()._get_help_string(action)


def _extras_sentence(name: str) -> str:
    """What a sub-command's ``--help`` says about the extras it needs."""
    from pih_gym.extras import EXTRA_OF_MODULE

    extras = sorted({EXTRA_OF_MODULE[module] for module in NEEDS[name]})
    if not extras:
        return "Needs only the core install."
    return f"Needs the {', '.join(extras)} extra{'s' * (len(extras) > 1)}: pip install " \
           f"'pih-gym[{','.join(extras)}]'."


def _common_options() -> argparse.ArgumentParser:
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("-v", "--verbose", action="count", default=0,
                        help="more messages (-v: debug)")
    common.add_argument("-q", "--quiet", action="count", default=0,
                        help="fewer messages: -q warnings only and no progress, -qq errors only")
    return common


def _command(sub: Any, name: str, summary: str, description: str) -> argparse.ArgumentParser:
    """A sub-command with a one-line ``summary`` (the top ``--help``), a ``description`` (its
    own ``--help``, ending with the extras it needs), ``-v``/``-q`` and the defaults shown."""
    text = textwrap.fill(summary.replace("%%", "%") + ".", 88)  # descriptions: no %-format
    return sub.add_parser(name, help=summary, parents=[_common_options()],
                          description=f"{text}\n\n{description}\n{_extras_sentence(name)}",
                          formatter_class=HelpFormatter)


def build_parser() -> argparse.ArgumentParser:
    """The ``pih-gym`` parser, one sub-parser per sub-command."""
    return _build()[0]


def command_parsers() -> dict[str, argparse.ArgumentParser]:
    """Sub-command name → its parser (e.g. to check every ``--help``)."""
    return dict(_build()[1].choices)


def _build() -> tuple[argparse.ArgumentParser, Any]:
    import pih_gym

    parser = argparse.ArgumentParser(prog="pih-gym", description=__doc__,
                                     formatter_class=HelpFormatter)
    parser.add_argument("--version", action="version",
                        version=f"pih-gym {pih_gym.__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    induction = _command(
        sub, "reproduce-induction",
        "the paper's induction simulation (Sec. III-B): K_n20..K_n120 and K_d20, K_d30",
        "A 20 mm peg above a flat plate is commanded 20 mm below the surface with each matrix;\n"
        "writes OUT/induction.csv, OUT/induction.png and OUT/command.json, prints the table and\n"
        "exits 1 if a run diverged.")
    induction.add_argument("--out", required=True, help="output directory")
    induction.add_argument("--frictions", type=float, nargs="+", default=None,
                           help="friction coefficients (default: 0.4 0)")
    induction.add_argument("--duration", type=float, default=None,
                           help="simulated seconds per run (default: 6)")
    induction.add_argument("--dob-cutoff-hz", type=float, default=None,
                           help="disturbance-observer cutoff g [Hz] (default: the config's)")
    induction.set_defaults(func=_reproduce_induction)

    from pih_gym.envs.registry import ENV_VERSIONS, PEG_ENV_IDS
    from pih_gym.evaluation import EVALUATION_HORIZON_S, GRIDS
    from pih_gym.policies import BASELINES

    evaluation = _command(
        sub, "evaluate",
        "policies on the paper's grid of hole position errors (Sec. III-C): results.csv, "
        "summary.md, heat maps, one episode's time series",
        "Every policy runs on every peg at every grid location, --trials times, on the same\n"
        "seeds. A saved model runs only on the peg it was trained on (its model.json) unless\n"
        "--any-peg is given. An --out holding an earlier evaluation is refused (or --overwrite).")
    evaluation.add_argument("--policy", nargs="+", default=["analytic", "rcc"],
                            metavar="NAME|MODEL.zip",
                            help=f"baselines ({', '.join(BASELINES)}; the analytic and symmetric "
                                 "designs for another delta_set as e.g. "
                                 "analytic:delta_set_mm=7; the design with its 1 kHz entry "
                                 "schedule as analytic:scheduled), shipped models by name, or "
                                 "saved SB3 models")
    evaluation.add_argument("--peg", type=int, nargs="+", default=[20, 30],
                            choices=sorted(PEG_ENV_IDS), help="peg diameters [mm]")
    evaluation.add_argument("--any-peg", action="store_true",
                            help="evaluate saved models on pegs they were not trained on too "
                                 "(otherwise refused)")
    evaluation.add_argument("--grid", default="paper", choices=sorted(GRIDS),
                            help="paper: {-5,0,5}^2 mm; dense: 11x11 over ±8 mm")
    evaluation.add_argument("--trials", type=int, default=5, help="episodes per location")
    evaluation.add_argument("--env-version", type=int, choices=ENV_VERSIONS, default=None,
                            help="env version: 2, the machined parts under the paper's "
                                 "experiment as read in docs/fidelity/readings.md (default "
                                 "for the baselines); 1, the machined parts under v0's "
                                 "readings; 0, the idealised parts of the figures made before "
                                 "v1 (default for a saved model: the version it was trained "
                                 "on, its model.json)")
    evaluation.add_argument("--horizon", type=float, default=None, metavar="SECONDS",
                            help="episode horizon of every policy [s] (default: "
                                 f"{EVALUATION_HORIZON_S:g}, the paper's protocol; the env's "
                                 "own 15 s is the training horizon); same as --env-kwargs "
                                 "max_episode_s=SECONDS")
    evaluation.add_argument("--seed", type=int, default=0, help="base seed of the episodes")
    evaluation.add_argument("--workers", type=int, default=None,
                            help="parallel processes (default: 1, this process); with --ray: "
                                 "Ray actors (default: one per CPU of the cluster)")
    evaluation.add_argument("--ray", action="store_true",
                            help="run the episodes on Ray actors (same seeds, same rows as a "
                                 "serial run; needs pih-gym[sweep])")
    evaluation.add_argument("--address", default=None, metavar="ADDR",
                            help="with --ray: join the Ray cluster at ADDR (e.g. HEAD:6379) "
                                 "instead of starting a local instance")
    evaluation.add_argument("--out", required=True,
                            help="output directory (one holding an earlier evaluation: only "
                                 "with --overwrite)")
    evaluation.add_argument("--overwrite", action="store_true",
                            help="replace the files of an earlier evaluation in --out")
    evaluation.add_argument("--env-kwargs", nargs="+", default=None, metavar="KEY=VALUE",
                            help="env config overrides, KEY=VALUE or KEY:VALUE, values as JSON "
                                 "when they parse (e.g. friction=0.2 friction_range:[0.05,0.3])")
    evaluation.set_defaults(func=_with_ray_hint(_evaluate))

    trainer = _command(
        sub, "train",
        "train PPO or SAC (Stable-Baselines3): hyperparameters from training/hyperparams/"
        "<algo>.yml keyed by env id, atomic checkpoints, --resume",
        "A new run needs --algo, --env and --out; --resume RUN_DIR continues one from its\n"
        "newest complete checkpoint (a finished run only with a larger --total-timesteps).\n"
        "Options left out take the YAML's values (new run) or the run's (--resume).")
    trainer.add_argument("--algo", choices=("ppo", "sac"), default=None,
                         help="algorithm (required for a new run)")
    trainer.add_argument("--env", choices=pih_gym.ENV_IDS, default=None,
                         help="env id (required for a new run)")
    trainer.add_argument("--env-kwargs", nargs="+", default=None, metavar="KEY=VALUE",
                         help="env config overrides, KEY=VALUE or KEY:VALUE, values as JSON "
                              "when they parse")
    trainer.add_argument("--n-envs", type=int, default=None,
                         help="parallel envs (default: the YAML's n_envs)")
    from pih_gym.training.envs import LAYOUTS

    trainer.add_argument("--layout", choices=LAYOUTS, default=None,
                         help="how the envs run: subproc-batched (one batched loop per CPU "
                              "in worker processes, the default), batched (all in this "
                              "process, one batched loop), subproc (one process per env); "
                              "see training/README.md and pih-gym bench --training")
    trainer.add_argument("--torch-threads", type=int, default=None, metavar="N",
                         help="torch threads of the learner (default 1; the env workers always "
                              "use 1). 2 speeds SAC's updates ~1.1x on 2 cores, since they run "
                              "while the workers wait; a run's results depend on it")
    trainer.add_argument("--total-timesteps", type=int, default=None,
                         help="budget in agent steps counted from 0 (default: the YAML's "
                              "n_timesteps); with --resume, a new budget for the run")
    trainer.add_argument("--seed", type=int, default=None,
                         help="seed (default: 0 for a new run)")
    trainer.add_argument("--hyperparams", default=None, metavar="FILE",
                         help="YAML keyed by env id (default: training/hyperparams/<algo>.yml)")
    trainer.add_argument("--params", nargs="+", default=None, metavar="KEY=VALUE",
                         help="hyperparameter overrides, values as JSON when they parse "
                              "(e.g. learning_rate=1e-4 'policy_kwargs={\"net_arch\": [64, 64]}')")
    trainer.add_argument("--checkpoint-freq", type=int, default=None,
                         help="agent steps between atomic checkpoints (default: 20000)")
    trainer.add_argument("--keep-checkpoints", type=int, default=None,
                         help="complete checkpoints kept (default: 2)")
    trainer.add_argument("--eval-freq", type=int, default=None,
                         help="agent steps between evaluations on the held-out offsets "
                              "(default: 20000; 0: none)")
    trainer.add_argument("--resume", default=None, metavar="RUN_DIR",
                         help="continue RUN_DIR from its newest complete checkpoint")
    trainer.add_argument("--out", default=None, metavar="RUN_DIR", help="run directory")
    trainer.set_defaults(func=_train)

    sweep = _command(
        sub, "sweep",
        "trials of a sweep file (algorithms x envs x hyperparameters x seeds) on Ray Tune: "
        "one training run each, evaluated; resumable (docs/sweeps.md)",
        "Re-running the same command resumes: finished trials are skipped, interrupted ones\n"
        "continue from their newest checkpoint. Exits 1 if a trial failed. Needs pih-gym[sweep].")
    sweep.add_argument("sweep_file", metavar="SWEEP.yaml", help="the sweep file")
    sweep.add_argument("--out", required=True, metavar="DIR",
                       help="sweep directory: one run directory per trial, the summary (with "
                            "--address: shared by every node at the same path)")
    sweep.add_argument("--address", default=None, metavar="ADDR",
                       help="join the Ray cluster at ADDR (e.g. HEAD:6379); default: a local "
                            "Ray instance on this machine")
    sweep.add_argument("--num-cpus", type=int, default=None,
                       help="CPUs of the local Ray instance (default: all of this machine's)")
    sweep.set_defaults(func=_with_ray_hint(_sweep))

    report = _command(
        sub, "sweep-report",
        "a sweep's table (mean ± 95%% CI over seeds of success rate and insertion time) "
        "and learning curves with seed bands; no Ray needed",
        "Reads the run directories of a sweep's --out directory; writes a Markdown table and\n"
        "the figures.")
    report.add_argument("sweep_dir", metavar="DIR", help="the sweep's --out directory")
    report.add_argument("--out", default=None, help="output directory (default: DIR/report)")
    report.add_argument("--no-baselines", action="store_true",
                        help="leave the baselines' rows out")
    report.set_defaults(func=_sweep_report)

    bench = _command(
        sub, "bench", "tick cost against bare physics, controller breakdown, env throughput",
        "Times the 1 kHz tick against bare MuJoCo physics on the default scene, in this\n"
        "process (docs/benchmark.md); run it on an idle machine.")
    bench.add_argument("--out", default=None, help="write the figures as JSON")
    bench.add_argument("--quick", action="store_true", help="short measurements (noisy)")
    bench.add_argument("--training", action="store_true",
                       help="instead: PPO/SAC training throughput per env layout against its "
                            "env-only ceiling")
    bench.add_argument("--versions", action="store_true",
                       help="instead: the v2 and v1 envs against v0, env steps and PPO "
                            "training, in one run (pih_gym.bench_versions)")
    bench.set_defaults(func=_bench)

    curves = _command(
        sub, "curves",
        "learning curves (success rate, return vs agent steps) of training runs",
        "Training episodes from each run's Monitor files (a rolling mean) and the held-out\n"
        "evaluations from its eval/evaluations.npz, one line per run.")
    from pih_gym.training.curves import add_arguments as add_curves_arguments

    add_curves_arguments(curves)
    curves.set_defaults(func=_curves)

    soak = _command(
        sub, "soak",
        "many episodes of random, designed and extreme K, both pegs, all action modes: "
        "crashes, NaN, divergences, memory growth",
        "Episodes are short by default (0.5 s, starting 0.5 mm above the surface): resets,\n"
        "contacts and extreme actions; --max-episode-s 15 --start-height-m 0.002 gives the env's\n"
        "full-length episodes, through insertion and hunting. Exits 1 on a crash, a NaN\n"
        "observation or an unflagged blow-up.")
    from pih_gym.soak import add_arguments as add_soak_arguments

    add_soak_arguments(soak)
    soak.set_defaults(func=_soak)

    video = _command(
        sub, "video",
        "one episode to .mp4/.gif: the contact close-up beside its wrench, tilt, lateral error "
        "and K",
        "Needs pih-gym[video] and an OpenGL backend (MUJOCO_GL=egl or osmesa when headless).")
    from pih_gym.video import add_arguments as add_video_arguments

    add_video_arguments(video)
    video.set_defaults(func=_video)

    horizon = _command(
        sub, "horizon",
        "success against the episode horizon (15, 30, 60, 120 s) from one long evaluation",
        "An episode's first T seconds do not depend on its horizon, so one evaluation at a long\n"
        "horizon (--horizon 120) gives the success of every shorter one.\n"
        "Writes DIR/horizon.md and DIR/horizon.png.")
    from pih_gym.evaluation.horizon import add_arguments as add_horizon_arguments

    add_horizon_arguments(horizon)
    horizon.set_defaults(func=_horizon)
    return parser, sub


def _curves(args: argparse.Namespace) -> int:
    from pih_gym.training.curves import run

    return run(args)


def _soak(args: argparse.Namespace) -> int:
    from pih_gym.soak import run

    return run(args)


def _horizon(args: argparse.Namespace) -> int:
    from pih_gym.evaluation.horizon import run

    return run(args)


def _video(args: argparse.Namespace) -> int:
    from pih_gym.video import run

    return run(args)


def _bench(args: argparse.Namespace) -> int:
    from pih_gym.bench import main as bench_main

    argv = (["--out", args.out] if args.out else []) + (["--quick"] if args.quick else []) + \
        (["--training"] if args.training else []) + (["--versions"] if args.versions else [])
    return bench_main(argv)


def _progress(args: argparse.Namespace) -> bool:
    """Whether a sub-command shows its progress line or bar (not with ``-q``)."""
    return not args.quiet


def configure_logging(verbose: int = 0, quiet: int = 0) -> None:
    """The ``pih_gym`` loggers to stderr at INFO, DEBUG with ``verbose``, WARNING with one
    ``quiet``, ERROR with two; replaces the handler of an earlier call (so each ``main``
    writes to the ``sys.stderr`` of its time)."""
    level = {-1: logging.DEBUG, 0: logging.INFO, 1: logging.WARNING}.get(
        max(-1, min(quiet - verbose, 2)), logging.ERROR)
    root = logging.getLogger("pih_gym")
    for handler in list(root.handlers):
        if getattr(handler, "pih_gym_cli", False):
            root.removeHandler(handler)
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("%(message)s"))
    handler.pih_gym_cli = True  # type: ignore[attr-defined]
    root.addHandler(handler)
    root.setLevel(level)


def main(argv: Sequence[str] | None = None) -> int:
    from pih_gym.extras import missing_extra, require

    parser = build_parser()
    args = parser.parse_args(argv)
    configure_logging(args.verbose, args.quiet)
    what = f"pih-gym {args.command}"
    try:
        for module in NEEDS[args.command]:
            require(module, what)
        return int(args.func(args))
    except ModuleNotFoundError as exc:
        error = missing_extra(exc, what)
        if error is None:
            raise
        print(f"pih-gym: error: {error}", file=sys.stderr)  # exit status 2, as for Ray
        return 2
    except (ValueError, FileNotFoundError) as exc:
        parser.exit(2, f"pih-gym: error: {exc}\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
