"""Training and evaluation envs: picklable factories, held-out hole offsets, vectorisation.

``n_envs > 1`` runs the envs in ``SubprocVecEnv`` workers (``forkserver`` or ``spawn``: a fresh
interpreter, never a fork of a process holding MuJoCo/torch state), each of which calls
``torch.set_num_threads(1)`` first (docs/design.md: two torch threads on two cores slowed SB3's
update 5–10×). ``n_envs == 1`` uses ``DummyVecEnv`` in the learner's process. Every env is
wrapped in SB3's ``Monitor`` with ``info_keywords=("is_success",)``.

:func:`make_layout_vec_env` builds the training envs in one of the :data:`LAYOUTS`:
``subproc`` (the above), ``batched`` (:class:`~pih_gym.training.vec_env.BatchedPegInHoleVecEnv`:
all envs on one batched loop in the learner's process) or ``subproc-batched``
(:class:`~pih_gym.training.vec_env.SubprocBatchedVecEnv`: a batched loop per worker process);
the batched layouts are wrapped in SB3's ``VecMonitor`` (same statistics and ``is_success``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym


class HeldOutOffsets(gym.Wrapper):
    """Resets the hole to the next offset of a fixed list (cycling) through the env's
    ``options={"hole_offset": …}``; any ``n`` consecutive episodes cover all ``n`` offsets."""

    def __init__(self, env: gym.Env, offsets_m: Sequence[tuple[float, float]]) -> None:
        super().__init__(env)
        if not offsets_m:
            raise ValueError("offsets_m must not be empty")
        self.offsets_m = tuple((float(dx), float(dy)) for dx, dy in offsets_m)
        self._episode = 0

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        offset = self.offsets_m[self._episode % len(self.offsets_m)]
        self._episode += 1
        return self.env.reset(seed=seed, options={**(options or {}), "hole_offset": offset})


@dataclass(frozen=True)
class EnvFactory:
    """Builds one monitored env; picklable, so ``SubprocVecEnv`` workers can call it."""

    env_id: str
    env_kwargs: Mapping[str, Any] = field(default_factory=dict)
    max_episode_steps: int | None = None
    monitor_file: str | None = None
    """Path prefix of the ``Monitor`` CSV (``.monitor.csv`` is appended); None: no file."""
    offsets_m: tuple[tuple[float, float], ...] | None = None
    """Held-out hole offsets cycled through per episode (evaluation envs)."""
    torch_threads: int | None = 1
    """``torch.set_num_threads`` before building the env (None: leave as is)."""
    monitor: bool = True
    """Wrap the env in ``Monitor`` (False: the vector env gets a ``VecMonitor`` instead)."""

    def __call__(self) -> gym.Env:
        if self.torch_threads is not None:
            import torch

            torch.set_num_threads(self.torch_threads)
        from stable_baselines3.common.monitor import Monitor

        import pih_gym  # noqa: F401  (registers the ids in a fresh worker)

        env = gym.make(self.env_id, max_episode_steps=self.max_episode_steps,
                       **dict(self.env_kwargs))
        if self.offsets_m:
            env = HeldOutOffsets(env, self.offsets_m)
        if not self.monitor:
            return env
        return Monitor(env, filename=self.monitor_file, info_keywords=("is_success",))


def seed_each_env(venv: Any, seeds: Sequence[int]) -> list[int]:
    """Give env ``i`` of ``venv`` (a Stable-Baselines3 ``VecEnv`` of any layout, wrapped or not)
    the reset seed ``seeds[i]`` at its next reset, as ``venv.seed(s)`` does for ``s + i``
    (:meth:`~pih_gym.training.config.TrainConfig.seeds` says which). Returns the seeds set;
    ``ValueError`` unless there is one per env."""
    base = venv.unwrapped
    seeds = [int(s) for s in seeds]
    if len(seeds) != base.num_envs or any(s < 0 for s in seeds):
        raise ValueError(f"one non-negative seed per env: {base.num_envs} envs, got {seeds}")
    base._seeds = seeds  # what every SB3 VecEnv's reset reads (VecEnv.seed sets it)
    return seeds


def make_vec_env(factories: Sequence[EnvFactory], start_method: str = "forkserver"):
    """``SubprocVecEnv`` for several factories, ``DummyVecEnv`` for one (in this process, so
    its factory must not change the learner's torch threads: pass ``torch_threads=None``)."""
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    if len(factories) == 1:
        return DummyVecEnv(list(factories))
    import multiprocessing

    method = start_method if start_method in multiprocessing.get_all_start_methods() else "spawn"
    return SubprocVecEnv(list(factories), start_method=method)


def training_factories(env_id: str, env_kwargs: Mapping[str, Any], n_envs: int,
                       max_episode_steps: int, monitor_dir: str | Path | None
                       ) -> list[EnvFactory]:
    threads = 1 if n_envs > 1 else None
    return [EnvFactory(env_id, dict(env_kwargs), max_episode_steps,
                       None if monitor_dir is None else str(Path(monitor_dir) / f"train_{i}"),
                       torch_threads=threads)
            for i in range(n_envs)]


def evaluation_factories(env_id: str, env_kwargs: Mapping[str, Any], n_envs: int,
                         max_episode_steps: int, offsets_m: Sequence[tuple[float, float]],
                         monitor: bool = True) -> list[EnvFactory]:
    """Evaluation env ``i`` of ``n`` cycles through ``offsets_m[i::n]``, so an evaluation of
    ``len(offsets_m)`` episodes (SB3 splits them evenly among the envs) runs each offset once.
    ``monitor=False``: no ``Monitor`` (for a ``VecMonitor`` over the vector env)."""
    if len(offsets_m) % n_envs:
        raise ValueError(f"{len(offsets_m)} evaluation offsets cannot be split evenly among "
                         f"{n_envs} evaluation envs")
    offsets = tuple((float(dx), float(dy)) for dx, dy in offsets_m)
    threads = 1 if n_envs > 1 else None
    return [EnvFactory(env_id, dict(env_kwargs), max_episode_steps, None, offsets[i::n_envs],
                       torch_threads=threads, monitor=monitor) for i in range(n_envs)]


LAYOUTS = ("subproc", "batched", "subproc-batched")
"""Env layouts of :func:`make_layout_vec_env`."""


def make_layout_vec_env(layout: str, env_id: str, env_kwargs: Mapping[str, Any], n_envs: int,
                        max_episode_steps: int, monitor_dir: str | Path | None,
                        start_method: str = "forkserver", workers: int = 2):
    """The ``n_envs`` training envs of ``env_id`` in ``layout`` (one of :data:`LAYOUTS`), env
    ``i`` seeded ``s + i`` by ``venv.seed(s)`` in every layout. ``workers``: processes of
    ``subproc-batched`` (at most ``n_envs``). The batched layouts write one ``VecMonitor`` CSV
    ``monitor_dir/train_batched.monitor.csv`` for all envs (the ``train_*.monitor.csv`` that
    :mod:`~pih_gym.training.curves` reads); their envs truncate at ``max_episode_steps`` (the
    config's horizon, which the single envs' ``TimeLimit`` also uses)."""
    if layout not in LAYOUTS:
        raise ValueError(f"layout must be one of {LAYOUTS}, got {layout!r}")
    if layout == "subproc":
        return make_vec_env(training_factories(env_id, env_kwargs, n_envs, max_episode_steps,
                                               monitor_dir), start_method)
    from stable_baselines3.common.vec_env import VecMonitor

    from pih_gym.envs.registry import env_config

    config = env_config(env_id, env_kwargs)
    if config.max_episode_steps != max_episode_steps:
        raise ValueError(f"layout {layout!r} truncates at the config's horizon "
                         f"({config.max_episode_steps} steps), got max_episode_steps="
                         f"{max_episode_steps}")
    if layout == "batched":
        from pih_gym.training.vec_env import BatchedPegInHoleVecEnv

        venv = BatchedPegInHoleVecEnv(n_envs, config)
    else:
        from pih_gym.training.vec_env import SubprocBatchedVecEnv

        venv = SubprocBatchedVecEnv(n_envs, config, workers=workers, start_method=start_method)
    filename = None if monitor_dir is None else str(Path(monitor_dir) / "train_batched")
    return VecMonitor(venv, filename=filename, info_keywords=("is_success",))
