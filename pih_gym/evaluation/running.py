"""Running an evaluation: the episode tasks of every policy, peg, location and trial, in this
process, on spawned worker processes or on Ray actors (:mod:`pih_gym.execution`).

The seed of an episode depends only on ``(seed, location index, trial)``, so serial and parallel
runs give identical rows: each worker process, or Ray actor with ``backend="ray"``, builds its
own envs and policies (:class:`EpisodeRunner`) from the same episode tasks.
"""

from __future__ import annotations

import contextlib
import functools
import math
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from pih_gym.envs.registry import env_id_for_peg
from pih_gym.evaluation.episode import check_policies, make_env, run_episode
from pih_gym.evaluation.grid import (
    EVALUATION_HORIZON_S,
    EpisodeResult,
    EpisodeTask,
    episode_tasks,
    grid_locations,
    policy_label,
)

__all__ = ["BACKENDS", "DEFAULT_RECORD_LOCATION_MM", "EpisodeRunner", "evaluate", "with_horizon"]

BACKENDS = ("processes", "ray")
"""Where :func:`evaluate` runs episodes: local processes, or Ray actors."""

DEFAULT_RECORD_LOCATION_MM = (-5.0, -5.0)
"""Location whose first trial is recorded as a time series (Fig. exp_res)."""


class EpisodeRunner:
    """Envs and policies of one process, built on first use and kept for later tasks (the
    worker of :func:`pih_gym.execution.run_in_processes` and ``run_on_ray_actors``).

    ``torch_threads`` goes to :func:`pih_gym.policies.load_policy`: loading a saved model sets
    this process's torch thread count to it (None: unchanged)."""

    def __init__(self, env_kwargs: dict[str, Any], torch_threads: int | None = 1,
                 env_version: int | None = None) -> None:
        self.env_kwargs = env_kwargs
        self.torch_threads = torch_threads
        self.env_version = env_version
        self._cache: dict[tuple[str, int], tuple[Any, Any]] = {}

    def run(self, task: EpisodeTask) -> EpisodeResult:
        from pih_gym.policies import load_policy

        key = (task.policy, task.peg_mm)
        if key not in self._cache:
            env = make_env(task.policy, task.peg_mm, self.env_kwargs,
                           version=self.env_version)
            self._cache[key] = (env, load_policy(task.policy, env,
                                                 torch_threads=self.torch_threads))
        env, policy = self._cache[key]
        fields, trace = run_episode(env, policy, task.offset_mm, task.seed, task.record)
        return EpisodeResult(policy_label(task.policy), task.peg_mm, task.offset_mm[0],
                             task.offset_mm[1], task.trial, task.seed, trace=trace, **fields)

    def close(self) -> None:
        for env, _ in self._cache.values():
            env.close()
        self._cache.clear()


class _Progress:
    """A one-line progress report on stderr."""

    def __init__(self, total: int, enabled: bool) -> None:
        self.total = total
        self.enabled = enabled
        self.done = 0
        self.successes = 0
        self.start = time.monotonic()

    def update(self, result: EpisodeResult) -> EpisodeResult:
        """Count ``result`` (and report every ~5 % in a log file, every one on a terminal);
        returns it."""
        self.done += 1
        self.successes += result.success
        if self.enabled:
            self._report()
        return result

    def _report(self) -> None:
        tty = sys.stderr.isatty()
        every = 1 if tty else max(1, self.total // 20)  # a log file gets ~20 lines
        if self.done % every and self.done != self.total:
            return
        elapsed = time.monotonic() - self.start
        left = elapsed / self.done * (self.total - self.done)
        line = (f"evaluate: {self.done}/{self.total} episodes, {self.successes} inserted, "
                f"{_duration(elapsed)} elapsed, ~{_duration(left)} left")
        if tty:
            end = "\n" if self.done == self.total else ""
            sys.stderr.write(f"\r{line}  {end}")
        else:
            sys.stderr.write(line + "\n")
        sys.stderr.flush()


def _duration(seconds: float) -> str:
    minutes, secs = divmod(round(seconds), 60)
    return f"{minutes}m{secs:02d}s" if minutes else f"{secs}s"


def with_horizon(env_kwargs: dict[str, Any] | None, horizon_s: float | None
                 ) -> dict[str, Any]:
    """``env_kwargs`` with the evaluation's ``max_episode_s``: ``horizon_s``, or the one given
    in ``env_kwargs``, or :data:`EVALUATION_HORIZON_S`; ``ValueError`` when the two disagree."""
    kwargs = dict(env_kwargs or {})
    given = kwargs.get("max_episode_s")
    if horizon_s is not None:
        if given is not None and float(given) != float(horizon_s):
            raise ValueError(f"two horizons: horizon_s={horizon_s!r} and env_kwargs "
                             f"max_episode_s={given!r}; give one")
        kwargs["max_episode_s"] = horizon_s
    elif given is None:
        kwargs["max_episode_s"] = EVALUATION_HORIZON_S
    return kwargs


def evaluate(
    policies: Sequence[str | Path],
    pegs: Sequence[int] = (20, 30),
    grid: str = "paper",
    trials: int = 5,
    seed: int = 0,
    env_kwargs: dict[str, Any] | None = None,
    workers: int = 1,
    progress: bool = True,
    locations: Sequence[tuple[float, float]] | None = None,
    record_location: tuple[float, float] | None = DEFAULT_RECORD_LOCATION_MM,
    backend: str = "processes",
    ray_address: str | None = None,
    any_peg: bool = False,
    torch_threads: int | None = 1,
    horizon_s: float | None = None,
    env_version: int | None = None,
) -> list[EpisodeResult]:
    """Run every policy on every peg at every location of the grid, ``trials`` times.

    Args:
        policies: baseline names (:data:`pih_gym.policies.BASELINES`) or paths to SB3 models.
        pegs: peg diameters [mm] (:data:`pih_gym.envs.registry.PEG_ENV_IDS`).
        grid: a name in :data:`GRIDS`; ignored when ``locations`` is given.
        trials: episodes per location (the paper: 5). Without randomisation in ``env_kwargs``
            (sensor noise, friction range, …) the trials of a location are identical.
        seed: base of the per-episode seeds (:func:`episode_seed`).
        env_kwargs: env keyword overrides for every policy (on top of each policy's action
            mode; an ``action_mode`` here overrides it). A ``max_episode_s`` here is the
            horizon (then ``horizon_s`` must be None or the same).
        workers: with ``backend="processes"``: processes (spawned; each builds its own envs), 1
            runs in this process; with ``backend="ray"``: Ray actors (each one CPU, its own
            envs), where 0 means one per CPU of the cluster.
        progress: one-line progress on stderr.
        locations: explicit hole errors ``(dx_mm, dy_mm)`` instead of the grid.
        record_location: the location whose first trial records a time series (``trace``);
            when it is not among the locations, the largest offset is recorded; None: none.
        backend: ``"processes"`` (local) or ``"ray"``: the same episodes (same seeds) on Ray
            actors, of a local instance or of the cluster at ``ray_address``
            (:func:`pih_gym.execution.ray_session`; needs ``pih-gym[sweep]``). Model files
            must exist at the same path on every node.
        ray_address: an existing Ray cluster (``HEAD:6379``); None: a local instance.
        any_peg: run saved models on pegs other than the one they were trained on (their
            ``model.json``); without it that raises ``ValueError`` naming the trained peg.
        torch_threads: torch threads while saved models run in this process (``workers=1``):
            set for the evaluation and restored afterwards (one thread: ~0.2 ms per
            ``predict`` of the small MLPs, against ~26 ms with torch's default on 2 cores).
            Worker processes and Ray actors always run one thread. None: leave torch's count.
        env_version: the env version of every policy (0: the idealised parts, 1: the machined
            ones, 2: the machined ones under the experiment's readings); None: a saved model's
            own, a baseline's the default (:data:`~pih_gym.envs.registry.DEFAULT_ENV_VERSION`).
        horizon_s: the episode horizon [s] of every policy (a saved model's training horizon
            does not apply); None: ``env_kwargs["max_episode_s"]`` if given, else
            :data:`~pih_gym.evaluation.grid.EVALUATION_HORIZON_S` (60 s, the paper's protocol).

    Returns the results ordered by policy, peg, location index, trial.
    """
    from pih_gym.execution import run_in_processes, run_on_ray_actors, torch_threads_limited
    from pih_gym.policies import is_baseline

    if isinstance(policies, (str, Path)):
        policies = [policies]
    if not policies:
        raise ValueError("give at least one policy")
    points = tuple((float(dx), float(dy)) for dx, dy in
                   (locations if locations is not None else grid_locations(grid)))
    if not points:
        raise ValueError("no locations to evaluate")
    if not isinstance(trials, int) or trials < 1:
        raise ValueError(f"trials must be an integer >= 1, got {trials!r}")
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
    low = 0 if backend == "ray" else 1
    if not isinstance(workers, int) or isinstance(workers, bool) or workers < low:
        raise ValueError(f"workers must be an integer >= {low}, got {workers!r}")
    if ray_address is not None and backend != "ray":
        raise ValueError(f"ray_address {ray_address!r} needs backend='ray'")
    for peg in pegs:
        env_id_for_peg(peg)  # ValueError naming the known pegs
    if backend == "ray":  # actors run elsewhere (another cwd, another node): absolute paths
        policies = [p if is_baseline(p) else str(Path(p).resolve()) for p in policies]
    labels = [policy_label(p) for p in policies]
    if len(set(labels)) != len(labels):
        raise ValueError(f"policy names must be distinct, got {labels}")
    env_kwargs = with_horizon(env_kwargs, horizon_s)
    check_policies(policies, pegs, env_kwargs, any_peg=any_peg)

    recorded = None
    if record_location is not None:
        wanted = (float(record_location[0]), float(record_location[1]))
        recorded = wanted if wanted in points else max(points, key=lambda p: math.hypot(*p))
    tasks = episode_tasks(policies, pegs, points, trials, seed, recorded)
    order = {(t.policy, t.peg_mm, t.location_index, t.trial): i for i, t in enumerate(tasks)}
    bar = _Progress(len(tasks), progress)
    single_thread_torch = any(not is_baseline(p) for p in policies)
    if backend == "processes" and workers == 1:
        limit = single_thread_torch and torch_threads is not None
        runner = EpisodeRunner(env_kwargs, torch_threads=torch_threads,
                               env_version=env_version)
        try:
            with torch_threads_limited(torch_threads) if limit else contextlib.nullcontext():
                results = [bar.update(runner.run(task)) for task in tasks]
        finally:
            runner.close()
    else:
        make_runner = functools.partial(EpisodeRunner, env_kwargs, torch_threads=torch_threads,
                                        env_version=env_version)
        if backend == "ray":
            done = run_on_ray_actors(make_runner, tasks, workers, ray_address,
                                     single_thread_torch=single_thread_torch)
        else:
            done = run_in_processes(make_runner, tasks, workers,
                                    single_thread_torch=single_thread_torch)
        results = [bar.update(result) for result in done]
    by_label = dict(zip(labels, (str(p) for p in policies), strict=True))
    results.sort(key=lambda r: order[(by_label[r.policy], r.peg_mm,
                                      points.index((r.dx_mm, r.dy_mm)), r.trial)])
    return results
