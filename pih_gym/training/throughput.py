"""Training throughput of PPO and SAC in each env layout, against the layout's env-only ceiling.

``pih-gym bench --training [--out FILE.json] [--quick]`` measures, in one run, on the default
env (``pih_gym/PegInHole-v0``, its default action mode) and for every layout of
:data:`~pih_gym.training.envs.LAYOUTS` it is given (``subproc``: today's ``pih-gym train``,
``SubprocVecEnv`` of 2 monitored single envs; ``batched``: ``BatchedPegInHoleVecEnv(N)`` in this
process; ``subproc-batched``: a batched loop of ``N / W`` envs in each of ``W`` workers):

* ``env_only_steps_per_s`` — agent steps per wall second of the layout's own vector env
  (same envs, same processes, its Monitor/VecMonitor) stepped with uniform random actions in
  ``[-1, 1]``, no policy, no learner: the ceiling of training on that layout. Timed in windows
  of ``window_steps`` agent steps before PPO, between PPO and SAC and after SAC; an algorithm's
  ceiling is the mean of the two windows beside its training, so a drift of the machine's speed
  enters it as it entered the training;
* ``training_steps_per_s`` — agent steps per wall second of ``model.learn`` (rollouts,
  VecNormalize, policy, learner updates; model construction excluded), the shipped
  hyperparameters of ``training/hyperparams/{ppo,sac}.yml`` with: PPO ``n_steps`` shortened so a
  rollout is ``rollout_samples`` agent steps over all envs (``rollouts`` rollouts, each followed
  by its 10-epoch update); SAC ``learning_starts`` shortened and ``gradient_steps`` per
  ``train_freq`` vector steps scaled to the layout's ``n_envs`` so that every layout makes the
  YAML's updates per agent step (``updates_per_agent_step``: 0.5, as the 2-env runs made
  before the batched default; the issue's comparison at equal learning work);
  ``sac_one_update_per_vector_step``: SAC with ``gradient_steps`` 1, where that differs (the
  updates per agent step fall as ``n_envs`` grows, and the throughput rises towards the
  env-only ceiling: the cost of the learner's work, ``training/README.md``);
* ``env_step_s`` — wall time the learner's process spends in the layout's ``step_async`` +
  ``step_wait`` during ``learn`` (the physics, or waiting for the workers' physics and pipes);
  ``other_s`` — the rest of the learn time outside ``train()``: policy inference, VecNormalize,
  the rollout/replay buffer, SB3's bookkeeping (the profile of where the time goes);
* ``learner_s`` — wall time inside SB3's ``train()`` (the gradient updates; wrapped and timed),
  ``learner_fraction`` = ``learner_s`` / learn wall time, ``learner_updates`` (PPO: ``train()``
  calls; SAC: gradient steps) and ``learner_s_per_update``;
* ``training_over_env_only`` — ``training_steps_per_s / env_only_steps_per_s`` (the issue's
  ≥ 0.75 goal), and ``over_subproc`` — each figure of a layout over the same figure of
  ``subproc`` in the same run (the issue's ≥ 1.8 goal for PPO training).

All figures are wall time: the work is spread over processes. On a loaded machine they mean
little alone; compare the ratios of one run (``docs/benchmark.md``). Each layout is measured in
a fresh interpreter of its own (``spawn``), as ``pih-gym train`` runs one layout per process:
measured one after another in one process, the later layouts' windows read 20-35 % lower than
the same layout measured alone (``docs/training_throughput/README.md``). The learner runs with
the layout's ``learner_threads`` torch threads (1 unless the layout says otherwise, as
``pih-gym train`` defaults to).
"""

from __future__ import annotations

import functools
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

ENV_ID = "pih_gym/PegInHole-v0"


def _timed_train(model: Any, record: dict[str, float]) -> None:
    """Wrap ``model.train`` (SB3's learner update) so ``record`` sums its wall time and counts
    its updates (PPO: calls; SAC/off-policy: the ``gradient_steps`` of each call)."""
    train = model.train

    @functools.wraps(train)
    def timed(*args: Any, **kwargs: Any) -> Any:
        start = time.perf_counter()
        try:
            return train(*args, **kwargs)
        finally:
            record["learner_s"] += time.perf_counter() - start
            steps = kwargs.get("gradient_steps", args[0] if args else 1)
            record["learner_updates"] += int(steps)

    model.train = timed


def _timed_steps(venv: Any, record: dict[str, float]) -> None:
    """Wrap ``venv.step_async`` / ``step_wait`` (this instance only) so ``record["env_step_s"]``
    sums the wall time the learner's process spends in the layout's vector step."""
    for name in ("step_async", "step_wait"):
        method = getattr(venv, name)

        def timed(*args: Any, _method: Callable[..., Any] = method, **kwargs: Any) -> Any:
            start = time.perf_counter()
            try:
                return _method(*args, **kwargs)
            finally:
                record["env_step_s"] += time.perf_counter() - start

        setattr(venv, name, timed)


def env_only_window(venv: Any, agent_steps: int, seed: int = 0) -> float:
    """Agent steps per wall second of ``venv`` stepped with uniform random actions for about
    ``agent_steps`` agent steps (whole vector steps, at least one) after a reset and 2 untimed
    warm-up steps."""
    rng = np.random.default_rng(seed)
    shape = (venv.num_envs, *venv.action_space.shape)
    venv.seed(seed)
    venv.reset()
    for _ in range(2):
        venv.step(rng.uniform(-1, 1, shape).astype(np.float32))
    vector_steps = max(1, round(agent_steps / venv.num_envs))
    actions = [rng.uniform(-1, 1, shape).astype(np.float32) for _ in range(vector_steps)]
    start = time.perf_counter()
    for a in actions:
        venv.step(a)
    return vector_steps * venv.num_envs / (time.perf_counter() - start)


def algo_hyperparams(algo: str, n_envs: int, *, rollout_samples: int, learning_starts: int,
                     quick: bool) -> dict[str, Any]:
    """The shipped section of ``algo`` for :data:`ENV_ID` with the bench's shortenings (see the
    module docstring); ``quick`` also shrinks the PPO minibatches/epochs and the SAC batch."""
    from pih_gym.training.config import default_hyperparams_path, load_hyperparams

    hp = load_hyperparams(default_hyperparams_path(algo), algo, ENV_ID)
    if algo == "ppo":
        hp["n_steps"] = max(2, rollout_samples // n_envs)
        if quick:
            hp.update(batch_size=16, n_epochs=1)
    else:
        hp["learning_starts"] = learning_starts
        if quick:
            hp["batch_size"] = 16
    return hp


def measure_training(venv: Any, algo: str, hp: dict[str, Any], agent_steps: int,
                     seed: int = 0) -> dict[str, Any]:
    """Train a fresh ``algo`` model (``hp``; VecNormalize over ``venv`` when it normalises) for
    ``agent_steps`` and time it (see the module docstring)."""
    from stable_baselines3.common.vec_env import VecNormalize

    from pih_gym.training.config import algo_class, algo_kwargs, normalize_kwargs

    norm = normalize_kwargs(algo, hp)
    env = VecNormalize(venv, **norm) if norm is not None else venv
    venv.seed(seed)
    model = algo_class(algo)(env=env, seed=seed, device="cpu", verbose=0,
                             **algo_kwargs(algo, hp))
    record = {"learner_s": 0.0, "learner_updates": 0, "env_step_s": 0.0}
    _timed_train(model, record)
    _timed_steps(venv, record)
    start = time.perf_counter()
    try:
        model.learn(agent_steps)
    finally:
        wall = time.perf_counter() - start
        for name in ("step_async", "step_wait"):  # the class's own methods again
            vars(venv).pop(name, None)
    steps = int(model.num_timesteps)
    out: dict[str, Any] = {
        "agent_steps": steps, "learn_wall_s": wall, "training_steps_per_s": steps / wall,
        "env_step_s": record["env_step_s"],
        "other_s": wall - record["learner_s"] - record["env_step_s"],
        "learner_s": record["learner_s"], "learner_fraction": record["learner_s"] / wall,
        "learner_updates": record["learner_updates"],
        "learner_s_per_update": record["learner_s"] / max(1, record["learner_updates"]),
    }
    if algo == "sac":
        train_freq = int(hp.get("train_freq", 1))
        out["updates_per_agent_step"] = int(hp.get("gradient_steps", 1)) / \
            (train_freq * venv.num_envs)
    else:
        out["rollout_samples"] = int(hp["n_steps"]) * venv.num_envs
    return out


def _layout_envs(layout: str, n_envs: int, workers: int) -> Any:
    from pih_gym.envs.registry import env_config
    from pih_gym.training.envs import make_layout_vec_env

    return make_layout_vec_env(layout, ENV_ID, {}, n_envs,
                               env_config(ENV_ID, {}).max_episode_steps, None, workers=workers)


DEFAULT_LAYOUTS: tuple[tuple[str, int] | tuple[str, int, int], ...] = (
    ("subproc", 2), ("batched", 16), ("subproc-batched", 16), ("subproc-batched", 16, 2))
"""(layout, n_envs[, learner_threads]) measured by default: the ``SubprocVecEnv`` of 2 single
envs (``pih-gym train`` before the batched default), the batched env in the learner's process,
a batched env of 8 in each of 2 workers (the default since), and the same with 2 torch threads in
the learner (whose updates run while the workers wait for the next actions)."""


def layout_key(layout: str, n_envs: int, learner_threads: int = 1) -> str:
    """``"subproc-batched(16)"``; ``"subproc-batched(16), 2 threads"`` for 2 learner threads."""
    return f"{layout}({n_envs})" + ("" if learner_threads == 1 else
                                    f", {learner_threads} threads")


def _layout_process(conn: Any, layout: str, n_envs: int, learner_threads: int,
                    kwargs: dict[str, Any]) -> None:
    """Body of the fresh process of :func:`measure_layout_alone`: ``("ok", figures)`` or
    ``("error", traceback)`` through ``conn``."""
    import traceback

    from pih_gym.execution import set_torch_threads

    try:
        set_torch_threads(learner_threads)
        conn.send(("ok", measure_layout(layout, n_envs, **kwargs)))
    except BaseException:  # reported to the parent, which raises it
        conn.send(("error", traceback.format_exc()))
    finally:
        conn.close()


def measure_layout_alone(layout: str, n_envs: int, learner_threads: int = 1,
                         **kwargs: Any) -> dict[str, Any]:
    """:func:`measure_layout` in a fresh ``spawn`` interpreter with ``learner_threads`` torch
    threads (``RuntimeError`` with the child's traceback if it fails); the figures also carry
    ``learner_threads``."""
    import multiprocessing

    ctx = multiprocessing.get_context("spawn")
    parent, child = ctx.Pipe(duplex=False)
    process = ctx.Process(target=_layout_process,
                          args=(child, layout, n_envs, learner_threads, kwargs))
    process.start()
    child.close()
    try:
        status, value = parent.recv()
    except EOFError:
        status, value = "error", "the process exited without a result"
    finally:
        process.join()
        parent.close()
    if status != "ok":
        raise RuntimeError(f"measuring {layout_key(layout, n_envs, learner_threads)} failed "
                           f"(exit code {process.exitcode}):\n{value}")
    return {**value, "learner_threads": learner_threads}


def measure_layout(layout: str, n_envs: int, *, workers: int = 2, window_steps: int,
                   ppo_steps: int, sac_steps: int, rollout_samples: int,
                   learning_starts: int, quick: bool) -> dict[str, Any]:
    """The figures of one layout: env-only windows around PPO and SAC training (and
    ``sac_one_update_per_vector_step``) on one vector env (built once, so every figure uses
    the same envs and processes)."""
    venv = _layout_envs(layout, n_envs, workers)
    try:
        env_only_window(venv, max(n_envs, window_steps // 8))  # first use: caches, page faults
        windows = [env_only_window(venv, window_steps)]
        out: dict[str, Any] = {"layout": layout, "n_envs": n_envs}
        if layout == "subproc-batched":
            out["workers"] = workers
        sac_steps_per_call = sac_gradient_steps(n_envs)
        runs = [("ppo", "ppo", ppo_steps, None), ("sac", "sac", sac_steps, sac_steps_per_call)]
        if sac_steps_per_call != 1:
            runs.append(("sac_one_update_per_vector_step", "sac", sac_steps, 1))
        for name, algo, steps, gradient_steps in runs:
            hp = algo_hyperparams(algo, n_envs, rollout_samples=rollout_samples,
                                  learning_starts=learning_starts, quick=quick)
            if gradient_steps is not None:
                hp["gradient_steps"] = gradient_steps
            figures = measure_training(venv, algo, hp, steps)
            windows.append(env_only_window(venv, window_steps))
            ceiling = (windows[-2] + windows[-1]) / 2
            figures["env_only_steps_per_s"] = ceiling
            figures["training_over_env_only"] = figures["training_steps_per_s"] / ceiling
            out[name] = figures
        out["env_only_windows_steps_per_s"] = windows
    finally:
        venv.close()
    return out


def sac_gradient_steps(n_envs: int) -> int:
    """SAC ``gradient_steps`` per ``train_freq`` vector steps of ``n_envs`` envs that make the
    YAML's updates per agent step (``gradient_steps / (train_freq * n_envs)`` of its own
    ``n_envs``); ``ValueError`` when that is not a whole number."""
    from pih_gym.training.config import default_hyperparams_path, load_hyperparams

    hp = load_hyperparams(default_hyperparams_path("sac"), "sac", ENV_ID)
    shipped_n, steps = int(hp.get("n_envs", 1)), int(hp.get("gradient_steps", 1))
    if (steps * n_envs) % shipped_n:
        raise ValueError(f"{n_envs} envs cannot make the YAML's {steps} gradient steps per "
                         f"{shipped_n} envs in whole gradient steps")
    return steps * n_envs // shipped_n


ALGO_RUNS = ("ppo", "sac", "sac_one_update_per_vector_step")
"""The trainings of a layout (``sac_one_update_per_vector_step`` only where it differs from
``sac``)."""
RATIO_KEYS = ("training_steps_per_s", "env_only_steps_per_s", "learner_s_per_update")


def run_training_benchmark(quick: bool = False,
                           layouts: Sequence[tuple[str, int] | tuple[str, int, int]]
                           = DEFAULT_LAYOUTS, workers: int = 2) -> dict[str, Any]:
    """All figures (see the module docstring), each layout (``(layout, n_envs)`` or
    ``(layout, n_envs, learner_threads)``) in a fresh process; ``quick``: tiny budgets (for
    tests)."""
    budgets = dict(window_steps=32, ppo_steps=64, sac_steps=48, rollout_samples=32,
                   learning_starts=16) if quick else \
        dict(window_steps=2048, ppo_steps=8192, sac_steps=4096, rollout_samples=2048,
             learning_starts=512)
    result: dict[str, Any] = {"env_id": ENV_ID, "quick": quick, "budgets": budgets,
                              "layouts": {}}
    for spec in layouts:
        result["layouts"][layout_key(*spec)] = measure_layout_alone(
            *spec, workers=workers, quick=quick, **budgets)
    base = next((v for k, v in result["layouts"].items() if k.startswith("subproc(")), None)
    if base is not None:
        for figures in result["layouts"].values():
            for name in ALGO_RUNS:
                if name in figures:  # SAC's variant: against the reference's equal updates
                    reference = base[name.removesuffix("_one_update_per_vector_step")]
                    figures[name]["over_subproc"] = {
                        k: figures[name][k] / reference[k] for k in RATIO_KEYS}
    return result


def format_training_table(result: dict[str, Any]) -> str:
    lines = ["| layout | algo | training steps/s | env-only steps/s | training / env-only | "
             "learner share | env step share | other share | s per update | "
             "training / subproc |", "|---" * 10 + "|"]
    for key, figures in result["layouts"].items():
        for algo in (name for name in ALGO_RUNS if name in figures):
            f = figures[algo]
            over = f.get("over_subproc", {}).get("training_steps_per_s")
            lines.append(f"| {key} | {algo} | {f['training_steps_per_s']:.1f} | "
                         f"{f['env_only_steps_per_s']:.1f} | {f['training_over_env_only']:.2f} | "
                         f"{f['learner_fraction']:.2f} | "
                         f"{f['env_step_s'] / f['learn_wall_s']:.2f} | "
                         f"{f['other_s'] / f['learn_wall_s']:.2f} | "
                         f"{f['learner_s_per_update']:.4f} | "
                         f"{'' if over is None else f'{over:.2f}'} |")
    return "\n".join(lines)


def main(out: str | None, quick: bool,
         printer: Callable[[str], None] = print) -> dict[str, Any]:
    """Run, print the table, write ``out`` (JSON) when given."""
    import json
    from pathlib import Path

    result = run_training_benchmark(quick=quick)
    printer(format_training_table(result))
    if out:
        Path(out).write_text(json.dumps(result, indent=1, default=float))
    return result
