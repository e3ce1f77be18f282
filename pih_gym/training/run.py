"""Train or resume one run: ``train(config, run_dir)``, ``resume(run_dir)``; ``load_trained``.

A run directory::

    config.yml          resolved TrainConfig (+ seeds, policy interface, full env config)
    command.json        every invocation: argv, cwd, time, start step, seeds
    versions.json       python, numpy, torch, SB3, gymnasium, mujoco, pin, pih_gym (+ git)
    throughput.json     agent steps/s of every invocation (and of the whole run)
    checkpoints/        atomic checkpoints (pih_gym.training.checkpoints)
    eval/evaluations.npz  the held-out evaluation curve (SB3's EvalCallback format)
    logs/run_<k>/       invocation k: progress.csv, TensorBoard events (when tensorboard is
                        importable), Monitor CSVs of the training envs
    best/               best evaluated model (model.zip, vecnormalize.pkl, env_kwargs.json)
    model.zip           final model, with vecnormalize.pkl, env_kwargs.json and model.json
                        beside it: ``pih-gym evaluate --policy RUN_DIR/model.zip`` loads it
"""

from __future__ import annotations

import dataclasses
import datetime as dt
import importlib.util
import json
import logging
import os
import platform
import subprocess
import sys
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pih_gym.artifacts import (
    MODEL_FILE,
    MODEL_META_FILE,
    load_model,
    load_vecnormalize,
    model_file,
)
from pih_gym.artifacts import read_model_meta as read_model_json
from pih_gym.execution import set_torch_threads
from pih_gym.training.checkpoints import (
    Checkpoint,
    CheckpointManager,
    atomic_write_json,
    atomic_write_text,
    publish_model,
    read_checkpoint,
)
from pih_gym.training.config import (
    ENV_SEEDS_KEY,
    LAGRANGIAN_KEY,
    TrainConfig,
    algo_class,
    algo_kwargs,
    interface_mismatch,
    normalize_kwargs,
    policy_env_kwargs,
    policy_interface,
)
from pih_gym.training.envs import seed_each_env
from pih_gym.training.warm_start import ACTOR_WARMUP_KEY, initialise

logger = logging.getLogger(__name__)

CONFIG_FILE = "config.yml"
COMMAND_FILE = "command.json"
VERSIONS_FILE = "versions.json"
THROUGHPUT_FILE = "throughput.json"
VERSION_DISTRIBUTIONS = {"numpy": "numpy", "torch": "torch", "stable_baselines3":
                         "stable-baselines3", "gymnasium": "gymnasium", "mujoco": "mujoco",
                         "pin": "pin", "pih_gym": "pih-gym", "pyyaml": "pyyaml"}


@dataclass(frozen=True)
class TrainResult:
    """What one invocation did."""

    run_dir: Path
    model_path: Path
    num_timesteps: int
    start_timesteps: int
    wall_s: float
    steps_per_s: float
    checkpoint: Checkpoint

    def summary(self) -> str:
        trained = self.num_timesteps - self.start_timesteps
        return (f"{trained} agent steps in {self.wall_s:.1f} s ({self.steps_per_s:.1f} steps/s); "
                f"num_timesteps {self.num_timesteps}; model {self.model_path}")


# ----------------------------------------------------------------------------- records
def package_versions() -> dict[str, Any]:
    """Versions of the interpreter, the numerical stack and pih_gym (+ its git commit)."""
    from importlib import metadata

    versions: dict[str, Any] = {"python": platform.python_version(),
                                "platform": platform.platform()}
    for key, dist in VERSION_DISTRIBUTIONS.items():
        try:
            versions[key] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            versions[key] = None
    source = Path(__file__).resolve().parents[2]
    try:
        commit = subprocess.run(["git", "-C", str(source), "rev-parse", "HEAD"], text=True,
                                capture_output=True, timeout=10, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(source), "status", "--porcelain"], text=True,
                               capture_output=True, timeout=10, check=True).stdout.strip()
        versions["git_commit"] = commit
        versions["git_dirty"] = bool(dirty)
    except (OSError, subprocess.SubprocessError):
        pass
    return versions


def optional_features() -> dict[str, bool]:
    """TensorBoard logging and SB3's progress bar are used only when their packages import."""
    def found(name: str) -> bool:
        return importlib.util.find_spec(name) is not None

    return {"tensorboard": found("tensorboard"), "progress_bar": found("tqdm") and found("rich")}


def _read_json(path: Path, default: Any) -> Any:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return default


def _model_meta(config: TrainConfig) -> dict[str, Any]:
    return {"algo": config.algo, "env_id": config.env_id, "interface": config.interface(),
            "seed": config.seed}


# ----------------------------------------------------------------------------- train
def train(config: TrainConfig, run_dir: str | Path, *, resume: bool = False,
          argv: Sequence[str] | None = None, progress_bar: bool | None = None,
          verbose: int = 1) -> TrainResult:
    """Train ``config`` into ``run_dir`` (new, or empty), or continue it (``resume=True``: from
    the newest complete checkpoint, timestep counter intact, until ``config.total_timesteps``;
    a run whose checkpoint has reached that budget and whose final model is published raises
    ``ValueError`` before anything is written — raise the budget to train on; one killed
    between its last checkpoint and publishing the model only publishes it).

    ``progress_bar``: SB3's bar (None: when tqdm and rich import and ``verbose``).
    """
    from stable_baselines3.common.callbacks import CallbackList
    from stable_baselines3.common.logger import configure
    from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm

    from pih_gym.training.callbacks import (
        ActorWarmupCallback,
        AtomicCheckpointCallback,
        HeldOutEvalCallback,
        PublishBestCallback,
    )
    from pih_gym.training.envs import make_layout_vec_env

    run_dir = Path(run_dir)
    features = optional_features()
    if progress_bar is None:
        progress_bar = features["progress_bar"] and verbose > 0
    if progress_bar and not features["progress_bar"]:
        raise ValueError("the progress bar needs tqdm and rich (pip install 'pih-gym[progress]')")
    set_torch_threads(config.torch_threads)

    if resume:
        saved = TrainConfig.load(run_dir)
        _check_same_run(saved, config)
        manager = CheckpointManager(run_dir, keep=config.keep_checkpoints)
        checkpoint = manager.newest()
        if checkpoint is None:
            raise FileNotFoundError(f"no complete checkpoint in {run_dir / 'checkpoints'}")
        interface_mismatch(checkpoint.meta.get("interface", {}), config.interface(),
                           f"checkpoint {str(checkpoint.path)!r}")
        if checkpoint.step >= config.total_timesteps and _published_at(run_dir, checkpoint.step):
            # nothing to train and nothing to publish: say so, write nothing
            raise ValueError(
                f"run {str(run_dir)!r} has finished: its newest checkpoint is at "
                f"{checkpoint.step} agent steps, its budget total_timesteps="
                f"{config.total_timesteps}; to train on, give a larger budget, e.g. "
                f"--resume {run_dir} --total-timesteps {2 * checkpoint.step}")
        start_timesteps = checkpoint.step
    else:
        if run_dir.exists() and any(run_dir.iterdir()):
            raise ValueError(f"{run_dir} is not empty; continue that run with --resume "
                             f"{run_dir} or choose another --out")
        run_dir.mkdir(parents=True, exist_ok=True)
        atomic_write_text(run_dir / CONFIG_FILE, config.to_yaml())
        atomic_write_json(run_dir / VERSIONS_FILE, package_versions())
        manager = CheckpointManager(run_dir, keep=config.keep_checkpoints)
        checkpoint = None
        start_timesteps = 0

    commands = _read_json(run_dir / COMMAND_FILE, {"invocations": []})
    invocation = len(commands["invocations"]) + 1
    seeds = config.seeds(start_timesteps)
    commands["invocations"].append({
        "argv": list(sys.argv if argv is None else argv), "cwd": os.getcwd(),
        "started": dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds"),
        "resume": resume, "start_timesteps": start_timesteps, "seeds": seeds,
        "total_timesteps": config.total_timesteps, "features": features,
    })
    atomic_write_json(run_dir / COMMAND_FILE, commands)
    if resume:  # the budget may have been raised with --total-timesteps
        atomic_write_text(run_dir / CONFIG_FILE, config.to_yaml())

    log_dir = run_dir / "logs" / f"run_{invocation}"
    log_dir.mkdir(parents=True, exist_ok=True)
    interface_kwargs = policy_env_kwargs(config.env_id, config.env_kwargs)
    venv = make_layout_vec_env(config.layout, config.env_id, config.env_kwargs, config.n_envs,
                               config.max_episode_steps, log_dir, config.start_method,
                               workers=min(config.n_envs, os.cpu_count() or 1))
    eval_venv = None
    model = None
    penalty = None
    if LAGRANGIAN_KEY in config.hyperparams:
        from pih_gym.training.lagrangian import (
            LagrangeMultiplier,
            LagrangianPenalty,
            check_lagrangian,
            last_multiplier,
        )

        constraint = check_lagrangian(config.hyperparams[LAGRANGIAN_KEY])
        start_value = last_multiplier(run_dir) if resume else None
        multiplier = LagrangeMultiplier(
            constraint["limit"], constraint["learning_rate"],
            constraint["initial"] if start_value is None else start_value)
        venv = penalty = LagrangianPenalty(venv, multiplier, constraint["cost"])
    try:
        model = _model(config, venv, checkpoint, seeds["model"])
        venv = model.get_env()
        seed_each_env(venv, seeds["train_envs"])  # SB3 gave env i model seed + i
        formats = ["csv"] + (["tensorboard"] if features["tensorboard"] else []) + \
            (["stdout"] if verbose > 0 else [])
        model.set_logger(configure(str(log_dir), formats))
        off_policy = isinstance(model, OffPolicyAlgorithm)

        def meta() -> dict[str, Any]:
            return _model_meta(config)

        def save_checkpoint() -> Checkpoint:
            return manager.save(model, model.get_vec_normalize_env(), meta=meta(),
                                env_kwargs=interface_kwargs, replay_buffer=off_policy)

        checkpoints = AtomicCheckpointCallback(manager, config.checkpoint_freq, meta=meta,
                                               env_kwargs=interface_kwargs,
                                               replay_buffer=off_policy)
        callbacks: list[Any] = [checkpoints]
        if config.hyperparams.get(ACTOR_WARMUP_KEY):
            callbacks.append(ActorWarmupCallback(config.hyperparams[ACTOR_WARMUP_KEY]))
        if penalty is not None:
            from pih_gym.training.lagrangian import LAGRANGE_CSV, LagrangeCallback

            callbacks.append(LagrangeCallback(penalty, run_dir / LAGRANGE_CSV))
        evaluation = None
        if config.eval_freq > 0:
            eval_venv = _evaluation_env(config, seeds["eval_envs"],
                                        None if penalty is None else penalty.cost)
            best = PublishBestCallback(run_dir / "best", meta=meta, env_kwargs=interface_kwargs)
            evaluation = HeldOutEvalCallback(
                eval_venv, log_dir=run_dir / "eval", eval_freq_steps=config.eval_freq,
                n_envs=config.n_envs, n_eval_episodes=len(config.eval_offsets_m),
                callback_on_new_best=best, verbose=verbose)
            if resume:
                evaluation.restore(start_timesteps)
            callbacks.append(evaluation)

        if not resume:  # step 0: a run killed before its first periodic checkpoint resumes too
            checkpoint = save_checkpoint()
        remaining = config.total_timesteps - model.num_timesteps
        start = time.perf_counter()
        interrupted = False
        if remaining > 0:
            try:
                model.learn(remaining, callback=CallbackList(callbacks),
                            reset_num_timesteps=False, progress_bar=progress_bar)
            except KeyboardInterrupt:  # checkpoint what there is, then stop
                interrupted = True
        wall = time.perf_counter() - start
        tick = time.perf_counter()
        checkpoint = save_checkpoint()
        checkpoint_s = checkpoints.elapsed_s + time.perf_counter() - tick
        record = _throughput_record(invocation, start_timesteps, int(model.num_timesteps), wall,
                                    evaluation.elapsed_s if evaluation else 0.0, checkpoint_s,
                                    config.n_envs, interrupted, config.layout)
        _append_throughput(run_dir, record)
        if interrupted:
            raise KeyboardInterrupt(f"interrupted; checkpoint {checkpoint.path} "
                                    f"(resume with --resume {run_dir})")
        model_path = publish_model(model, model.get_vec_normalize_env(), run_dir, meta=meta(),
                                   env_kwargs=interface_kwargs)
        _plot_run_curves(run_dir)
        if penalty is not None:
            _plot_multiplier(run_dir, penalty.multiplier.limit)
    finally:
        if model is not None:
            model.logger.close()
        for env in (venv, eval_venv):
            if env is not None:
                try:
                    env.close()
                except (OSError, EOFError):  # workers already gone (Ctrl-C reached them too)
                    pass
    return TrainResult(run_dir, model_path, int(model.num_timesteps), start_timesteps, wall,
                       record["steps_per_s"] or 0.0, checkpoint)


def _published_at(run_dir: Path, step: int) -> bool:
    """Whether ``run_dir/model.zip`` is the final model of ``step`` agent steps: its
    ``model.json`` says so and the zip (written last by ``publish_model``) is not older."""
    model, meta_path = run_dir / MODEL_FILE, run_dir / MODEL_META_FILE
    meta = read_model_json(model) or {}
    return (model.is_file() and meta.get("num_timesteps") == step
            and model.stat().st_mtime >= meta_path.stat().st_mtime)


CURVES_FILE = "curves.png"
"""Learning curves (success rate and return vs agent steps) written at the end of a run."""


def _plot_run_curves(run_dir: Path) -> None:
    from pih_gym.training.curves import plot_curves

    try:
        plot_curves({run_dir.name: run_dir}, run_dir / CURVES_FILE)
    except (FileNotFoundError, ValueError) as error:  # a plot is no reason to fail a run
        logger.warning("no learning curves for %s: %s", run_dir, error)


def _plot_multiplier(run_dir: Path, limit: float) -> None:
    from pih_gym.training.lagrangian import LAGRANGE_CSV, LAGRANGE_PNG, plot_multiplier

    if (run_dir / LAGRANGE_CSV).is_file():
        plot_multiplier(run_dir / LAGRANGE_CSV, run_dir / LAGRANGE_PNG, limit)


def _model(config: TrainConfig, venv: Any, checkpoint: Checkpoint | None, seed: int) -> Any:
    """A new model on ``venv`` (wrapped in VecNormalize when the config normalises), or the
    checkpoint's model with its VecNormalize statistics and replay buffer."""
    from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
    from stable_baselines3.common.vec_env import VecNormalize

    cls = algo_class(config.algo)
    if checkpoint is None:
        norm = normalize_kwargs(config.algo, config.hyperparams)
        if norm is not None:
            venv = VecNormalize(venv, **norm)
        model = cls(env=venv, seed=seed, device="cpu", verbose=0,
                    **algo_kwargs(config.algo, config.hyperparams))
        initialise(model, config.initial_action(), config.hyperparams)
        return model
    if checkpoint.vecnormalize_path is not None:
        venv = VecNormalize.load(str(checkpoint.vecnormalize_path), venv)
        venv.training = True
    model = cls.load(str(checkpoint.model_path), env=venv, device="cpu")
    if isinstance(model, OffPolicyAlgorithm):
        if checkpoint.replay_buffer_path is None:
            raise FileNotFoundError(f"checkpoint {checkpoint.path} has no replay buffer")
        model.load_replay_buffer(str(checkpoint.replay_buffer_path))
    model.set_random_seed(seed)
    return model


def _evaluation_env(config: TrainConfig, seeds: Sequence[int],
                    penalty_cost: str | None = None) -> Any:
    """The held-out evaluation envs (VecNormalize with frozen statistics, raw rewards, synced
    from the training env before every evaluation by SB3's EvalCallback), env ``i`` reset
    first with ``seeds[i]`` (:meth:`TrainConfig.seeds`).

    ``penalty_cost`` (the training env's :class:`LagrangianPenalty` cost, or None): the
    evaluation envs get a penalty layer too, at λ = 0 and never updated, so their rewards stay
    the unpenalised ones while the wrapper chain is as deep as the training env's."""
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    from pih_gym.training.envs import evaluation_factories, make_vec_env

    # single envs, whatever the training layout; but wrapped as deep as the training env
    # (SB3 syncs VecNormalize by walking both wrapper chains): VecMonitor for batched layouts
    vec_monitor = config.layout != "subproc"
    venv = make_vec_env(evaluation_factories(config.env_id, config.env_kwargs,
                                             config.eval_n_envs, config.max_episode_steps,
                                             config.eval_offsets_m, monitor=not vec_monitor),
                        config.start_method)
    if vec_monitor:
        venv = VecMonitor(venv, info_keywords=("is_success",))
    if penalty_cost is not None:
        from pih_gym.training.lagrangian import LagrangeMultiplier, LagrangianPenalty

        venv = LagrangianPenalty(venv, LagrangeMultiplier(limit=0.0, learning_rate=1.0),
                                 penalty_cost)
    norm = normalize_kwargs(config.algo, config.hyperparams)
    if norm is not None:
        venv = VecNormalize(venv, training=False, **{**norm, "norm_reward": False})
    seed_each_env(venv, seeds)
    return venv


def _throughput_record(invocation: int, start: int, end: int, wall_s: float, eval_s: float,
                       checkpoint_s: float, n_envs: int, interrupted: bool,
                       layout: str = "subproc") -> dict[str, Any]:
    steps = end - start
    busy = wall_s - eval_s - checkpoint_s
    return {
        "invocation": invocation, "start_timesteps": start, "end_timesteps": end,
        "agent_steps": steps, "wall_s": round(wall_s, 3),
        "steps_per_s": round(steps / wall_s, 2) if wall_s > 0 else None,
        "eval_s": round(eval_s, 3), "checkpoint_s": round(checkpoint_s, 3),
        "steps_per_s_excluding_eval_and_checkpoints": round(steps / busy, 2) if busy > 0
        else None,
        "n_envs": n_envs, "layout": layout, "interrupted": interrupted,
    }


def _append_throughput(run_dir: Path, record: dict[str, Any]) -> None:
    data = _read_json(run_dir / THROUGHPUT_FILE, {"invocations": []})
    data["invocations"] = [r for r in data.get("invocations", [])
                           if r.get("invocation") != record["invocation"]] + [record]
    steps = sum(r["agent_steps"] for r in data["invocations"])
    wall = sum(r["wall_s"] for r in data["invocations"])
    data["total"] = {"agent_steps": steps, "wall_s": round(wall, 3),
                     "steps_per_s": round(steps / wall, 2) if wall else None}
    atomic_write_json(run_dir / THROUGHPUT_FILE, data)


RESUMABLE_CHANGES = ("total_timesteps", "checkpoint_freq", "keep_checkpoints", "eval_freq")
"""The fields ``--resume`` may change: the budget and how often the run checkpoints and
evaluates (nothing that changes what is learnt)."""


def _check_same_run(saved: TrainConfig, requested: TrainConfig) -> None:
    """``ValueError`` naming every field (and env keyword) ``requested`` changes, with both
    values; a resumed run keeps its config."""
    diffs = []
    for f in dataclasses.fields(TrainConfig):
        if f.name in RESUMABLE_CHANGES or f.name == "hyperparams_file":
            continue
        ours, theirs = getattr(saved, f.name), getattr(requested, f.name)
        if f.name == "hyperparams":
            ours = {k: v for k, v in ours.items() if k != "n_timesteps"}
            theirs = {k: v for k, v in theirs.items() if k != "n_timesteps"}
        if ours != theirs:
            diffs.append(f"{f.name}: run {ours!r}, requested {theirs!r}")
    if diffs:
        raise ValueError("--resume continues a run with its own config; these differ from its "
                         "config.yml: " + "; ".join(diffs))


def resume_config(run_dir: str | Path, *, algo: str | None = None, env_id: str | None = None,
                  env_kwargs: Mapping[str, Any] | None = None, n_envs: int | None = None,
                  seed: int | None = None, total_timesteps: int | None = None,
                  hyperparams_file: str | Path | None = None,
                  overrides: Mapping[str, Any] | None = None,
                  **run_options: Any) -> TrainConfig:
    """The saved config of ``run_dir`` with a new budget (and ``run_options``: any of
    :data:`RESUMABLE_CHANGES`); every other option given must equal the saved one
    (``ValueError`` naming both values otherwise)."""
    unknown = sorted(set(run_options) - set(RESUMABLE_CHANGES))
    if unknown:
        raise ValueError(f"--resume cannot change {', '.join(unknown)}")
    saved = TrainConfig.load(run_dir)
    given = {"algo": algo, "env_id": env_id, "n_envs": n_envs, "seed": seed}
    diffs = [f"{k}: run {getattr(saved, k)!r}, requested {v!r}" for k, v in given.items()
             if v is not None and v != getattr(saved, k)]
    if env_kwargs is not None and dict(env_kwargs) != saved.env_kwargs:
        try:
            interface_mismatch(saved.interface(),
                               policy_interface(env_id or saved.env_id, env_kwargs),
                               f"run {str(run_dir)!r}")
        except ValueError as exc:
            diffs.append(str(exc))
        else:
            diffs.append(f"env_kwargs: run {saved.env_kwargs!r}, requested {dict(env_kwargs)!r}")
    if hyperparams_file is not None and saved.hyperparams_file is not None and \
            Path(hyperparams_file).resolve() != Path(saved.hyperparams_file):
        diffs.append(f"hyperparams_file: run {saved.hyperparams_file!r}, requested "
                     f"{str(Path(hyperparams_file).resolve())!r}")
    for key, value in (overrides or {}).items():
        if key == ENV_SEEDS_KEY:
            if value != saved.env_seeds:
                diffs.append(f"env_seeds: run {saved.env_seeds!r}, requested {value!r}")
        elif saved.hyperparams.get(key) != value:
            diffs.append(f"{key}: run {saved.hyperparams.get(key)!r}, requested {value!r}")
    if diffs:
        raise ValueError("--resume continues a run with its own config; " + "; ".join(diffs))
    changes: dict[str, Any] = {k: v for k, v in run_options.items() if v is not None}
    if total_timesteps is not None:
        changes["total_timesteps"] = int(total_timesteps)
        changes["hyperparams"] = {**saved.hyperparams, "n_timesteps": int(total_timesteps)}
    return dataclasses.replace(saved, **changes) if changes else saved


def resume(run_dir: str | Path, total_timesteps: int | None = None, **kwargs: Any
           ) -> TrainResult:
    """Continue ``run_dir`` from its newest complete checkpoint (see :func:`train`)."""
    config = resume_config(run_dir, total_timesteps=total_timesteps)
    return train(config, run_dir, resume=True, **kwargs)


# ----------------------------------------------------------------------------- loading
def read_model_meta(model_path: str | Path) -> dict[str, Any] | None:
    """``model.json`` beside a saved model (final, best or checkpoint; else the checkpoint's
    record), or None."""
    path = Path(model_path)
    meta = read_model_json(path)
    if meta is None:
        checkpoint = read_checkpoint(path.parent)
        meta = checkpoint.meta if checkpoint is not None else None
    return meta if isinstance(meta, dict) else None


def load_trained(model_path: str | Path, env_id: str | None = None,
                 env_kwargs: Mapping[str, Any] | None = None, *, algo: str | None = None
                 ) -> tuple[Any, Any | None]:
    """A model saved by a run (``RUN_DIR``, ``RUN_DIR/model.zip``, a ``best/`` or checkpoint
    directory) and its VecNormalize (frozen: ``training=False``; None without one).

    With ``env_id`` (and ``env_kwargs``) the model's ``model.json`` must match that env's policy
    interface — env id, action mode and ranges, observation flags, agent rate — and ``algo`` its
    algorithm: a mismatch raises ``ValueError`` naming both sides, before any shape error."""
    path = model_file(model_path)
    meta = read_model_meta(path)
    if meta is None:
        raise ValueError(f"{str(path)!r} has no {MODEL_META_FILE} beside it (not saved by "
                         "pih_gym.training)")
    if algo is not None and algo != meta.get("algo"):
        raise ValueError(f"model {str(path)!r} is a {str(meta.get('algo')).upper()} model, "
                         f"requested {algo.upper()}")
    if env_id is not None:
        interface_mismatch(meta.get("interface", {}), policy_interface(env_id, env_kwargs or {}),
                           f"model {str(path)!r}")
    return load_model(path, algo_class(meta["algo"])), load_vecnormalize(path)
