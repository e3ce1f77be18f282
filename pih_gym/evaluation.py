"""Evaluation of policies on a grid of hole position errors (paper Sec. III-C, Figs. exp_sr,
exp_time, exp_res).

Each episode fixes the hole's position error with ``env.reset(seed=…, options={"hole_offset":
(dx, dy)})`` — ``(dx, dy)`` is the true minus the nominal hole position, the paper's error — and
runs the policy until success, failure or the time limit. The seed of an episode depends only on
``(seed, location index, trial)``, so every policy and peg sees the same seeds, and serial and
parallel runs give identical rows (each worker process, or Ray actor with ``backend="ray"``,
builds its own envs from the same episode specs).

Grids (:data:`GRIDS`): ``paper`` = {−5, 0, 5} mm × {−5, 0, 5} mm (9 locations, offsets 0, 5 and
5√2 mm); ``dense`` = 11 × 11 over ±8 mm (a capture-region map).

Outputs (:func:`write_outputs`): ``results.csv`` (:data:`CSV_COLUMNS`), ``summary.md`` (success
counts per location as in Fig. exp_sr, insertion time per offset magnitude as in Fig. exp_time,
peak force), ``heatmap_<policy>_<peg>mm.png`` per policy and peg, ``heatmaps.png`` (all of them),
and ``episode_<policy>_<peg>mm.png``/``.csv``: the time series of one recorded episode
(Fig. exp_res; by default the (−5, −5) mm location, first trial).
"""

from __future__ import annotations

import csv
import math
import multiprocessing
import re
import sys
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "CSV_COLUMNS", "GRIDS", "PEG_ENV_IDS", "EpisodeResult", "check_policies", "episode_seed",
    "evaluate",
    "grid_locations", "make_env", "policy_label", "read_results_csv", "run_episode",
    "summary_markdown", "summary_tables", "write_outputs", "write_results_csv",
]

PEG_ENV_IDS: dict[int, str] = {20: "pih_gym/PegInHole-v0", 30: "pih_gym/PegInHole30-v0"}
"""Peg diameter [mm] → registered env id."""

CSV_COLUMNS = ("policy", "peg_mm", "dx_mm", "dy_mm", "trial", "seed", "success",
               "insertion_time_s", "max_force_n", "final_lateral_error_mm")

BACKENDS = ("processes", "ray")
"""Where :func:`evaluate` runs episodes: local processes, or Ray actors."""

DEFAULT_RECORD_LOCATION_MM = (-5.0, -5.0)
"""Location whose first trial is recorded as a time series (Fig. exp_res)."""


def _square_grid(half_range_mm: float, points: int) -> tuple[tuple[float, float], ...]:
    values = [round(float(v), 6) + 0.0 for v in np.linspace(-half_range_mm, half_range_mm,
                                                             points)]
    return tuple((dx, dy) for dx in values for dy in values)


GRIDS: dict[str, tuple[tuple[float, float], ...]] = {
    "paper": _square_grid(5.0, 3),
    "dense": _square_grid(8.0, 11),
}
"""Grid name → hole position errors ``(dx_mm, dy_mm)``, dx-major order (the location index)."""


def grid_locations(grid: str) -> tuple[tuple[float, float], ...]:
    """The locations of a named grid (``ValueError`` for an unknown name)."""
    if grid not in GRIDS:
        raise ValueError(f"unknown grid {grid!r}; choose from {sorted(GRIDS)}")
    return GRIDS[grid]


def episode_seed(seed: int, location_index: int, trial: int) -> int:
    """Reset seed of one episode, from ``(seed, location index, trial)`` only (not the policy
    or the peg): a 31-bit integer from :class:`numpy.random.SeedSequence`."""
    state = np.random.SeedSequence([int(seed), int(location_index), int(trial)]).generate_state(1)
    return int(state[0] >> 1)


def policy_label(name_or_path: str | Path) -> str:
    """Name of a policy in the results: the baseline name, or a model file's stem (its run
    directory's name when the file is the training run's ``model.zip``)."""
    from pih_gym.policies import is_baseline

    text = str(name_or_path)
    if is_baseline(text):
        return text
    path = Path(text)
    return path.parent.name if path.stem in ("model", "best_model") and path.parent.name \
        else path.stem


def _file_label(label: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.+-]", "_", label)


# ----------------------------------------------------------------------------- results
@dataclass
class EpisodeResult:
    """One evaluation episode; :data:`CSV_COLUMNS` plus ``outcome`` and the optional trace."""

    policy: str
    peg_mm: int
    dx_mm: float
    dy_mm: float
    trial: int
    seed: int
    success: bool
    insertion_time_s: float
    """Time from the start of the approach to success [s]; NaN on failure."""
    max_force_n: float
    """Peak measured tip force over the episode [N]."""
    final_lateral_error_mm: float
    """True lateral distance of the tip from the hole axis at the end [mm] (privileged)."""
    outcome: str = ""
    """``success``, ``timeout``, ``force`` (safety limit), ``lost`` or ``diverged``."""
    steps: int = 0
    trace: dict[str, np.ndarray] | None = field(default=None, repr=False, compare=False)
    """Per-agent-step time series (:func:`run_episode` with ``record=True``)."""

    @property
    def offset_mm(self) -> float:
        return math.hypot(self.dx_mm, self.dy_mm)

    def csv_row(self) -> dict[str, str]:
        return {
            "policy": self.policy,
            "peg_mm": str(self.peg_mm),
            "dx_mm": f"{self.dx_mm:g}",
            "dy_mm": f"{self.dy_mm:g}",
            "trial": str(self.trial),
            "seed": str(self.seed),
            "success": str(int(self.success)),
            "insertion_time_s": "" if math.isnan(self.insertion_time_s)
            else f"{self.insertion_time_s:.6g}",
            "max_force_n": f"{self.max_force_n:.6g}",
            "final_lateral_error_mm": f"{self.final_lateral_error_mm:.6g}",
        }


# ----------------------------------------------------------------------------- episodes
def make_env(policy: str | Path, peg_mm: int, env_kwargs: dict[str, Any] | None = None):
    """``gymnasium.make`` of the peg's env for a policy: its action mode (and, for a saved
    model, its ``env_kwargs.json``), then ``env_kwargs`` on top; the time limit follows the
    resolved config's ``max_episode_s``."""
    import gymnasium as gym

    import pih_gym  # noqa: F401  (registers the envs)
    from pih_gym.envs.config import PegInHoleConfig
    from pih_gym.policies import policy_env_kwargs

    if peg_mm not in PEG_ENV_IDS:
        raise ValueError(f"peg must be one of {sorted(PEG_ENV_IDS)} (mm), got {peg_mm!r}")
    env_id = PEG_ENV_IDS[peg_mm]
    kwargs = {**policy_env_kwargs(policy), **(env_kwargs or {})}
    config = PegInHoleConfig.from_kwargs(**{**gym.spec(env_id).kwargs, **kwargs})
    return gym.make(env_id, max_episode_steps=config.max_episode_steps, **kwargs)


def _command_position(env: Any) -> np.ndarray:
    """The env's current vertical command (plot-only access to its private trajectory)."""
    approach = getattr(env, "_approach", None)
    if approach is None:
        return np.full(3, np.nan)
    return approach(env.loop.time_s - env._t0).position


def _record(env: Any, info: dict[str, Any]) -> dict[str, Any]:
    """One sample of the time series: controller state and (privileged) true tip pose."""
    loop = env.loop
    controller = loop.controller
    tip, _ = loop.plant.tip_pose()
    hole, _ = loop.plant.hole_pose()
    surface_z = env.config.scene.nominal_hole_position_m[2]
    return {
        "time_s": info["sim_time_s"],
        "command_z_mm": 1e3 * (_command_position(env)[2] - surface_z),
        "tip_z_mm": 1e3 * (tip[2] - surface_z),
        "wrench": controller.wrench.copy(),
        "displacement": controller.admittance.displacement.copy(),
        "tip_error_mm": 1e3 * (tip[:2] - hole[:2]),
        "lateral_error_mm": 1e3 * info["lateral_error_m"],
        "insertion_depth_mm": 1e3 * info["insertion_depth_m"],
    }


def _stack(samples: list[dict[str, Any]]) -> dict[str, np.ndarray]:
    trace: dict[str, np.ndarray] = {}
    for key in ("time_s", "command_z_mm", "tip_z_mm", "lateral_error_mm", "insertion_depth_mm"):
        trace[key] = np.array([s[key] for s in samples], dtype=float)
    wrench = np.array([s["wrench"] for s in samples])  # (T, 6)
    displacement = np.array([s["displacement"] for s in samples])  # (T, 6)
    error = np.array([s["tip_error_mm"] for s in samples])  # (T, 2)
    for i, name in enumerate(("f_x_n", "f_y_n", "f_z_n", "tau_x_nm", "tau_y_nm", "tau_z_nm")):
        trace[name] = wrench[:, i]
    trace["dx_admittance_mm"] = 1e3 * displacement[:, 0]
    trace["dy_admittance_mm"] = 1e3 * displacement[:, 1]
    trace["dz_admittance_mm"] = 1e3 * displacement[:, 2]
    trace["error_x_mm"] = error[:, 0]
    trace["error_y_mm"] = error[:, 1]
    return trace


def run_episode(env: Any, policy: Any, offset_mm: tuple[float, float], seed: int,
                record: bool = False) -> tuple[dict[str, Any], dict[str, np.ndarray] | None]:
    """One episode with the hole error ``offset_mm``; returns the result fields (those of
    :class:`EpisodeResult` after ``trial``) and, with ``record``, the time series."""
    unwrapped = env.unwrapped
    offset_m = (1e-3 * offset_mm[0], 1e-3 * offset_mm[1])
    obs, info = env.reset(seed=int(seed), options={"hole_offset": offset_m})
    samples = [_record(unwrapped, info)] if record else []
    state = None
    start = True
    steps = 0
    terminated = truncated = False
    while not (terminated or truncated):
        action, state = policy.predict(obs, state=state, episode_start=np.array([start]),
                                       deterministic=True)
        start = False
        obs, _, terminated, truncated, info = env.step(action)
        steps += 1
        if record:
            samples.append(_record(unwrapped, info))
    success = bool(info["is_success"])
    if success:
        outcome = "success"
    elif info.get("diverged"):
        outcome = "diverged"
    elif terminated:
        lost = info["lateral_error_m"] > unwrapped.config.lost_distance_m
        outcome = "lost" if lost else "force"
    else:
        outcome = "timeout"
    time_s = info["insertion_time_s"]
    fields = {
        "success": success,
        "insertion_time_s": float(time_s) if success and time_s is not None else math.nan,
        "max_force_n": float(info["max_force_n"]),
        "final_lateral_error_mm": 1e3 * float(info["lateral_error_m"]),
        "outcome": outcome,
        "steps": steps,
    }
    return fields, (_stack(samples) if record else None)


@dataclass(frozen=True)
class _Task:
    policy: str
    peg_mm: int
    location_index: int
    offset_mm: tuple[float, float]
    trial: int
    seed: int
    record: bool


class _Runner:
    """Envs and policies of one process, built on first use and kept for later tasks."""

    def __init__(self, env_kwargs: dict[str, Any]) -> None:
        self.env_kwargs = env_kwargs
        self._cache: dict[tuple[str, int], tuple[Any, Any]] = {}

    def run(self, task: _Task) -> EpisodeResult:
        from pih_gym.policies import load_policy

        key = (task.policy, task.peg_mm)
        if key not in self._cache:
            env = make_env(task.policy, task.peg_mm, self.env_kwargs)
            self._cache[key] = (env, load_policy(task.policy, env))
        env, policy = self._cache[key]
        fields, trace = run_episode(env, policy, task.offset_mm, task.seed, task.record)
        return EpisodeResult(policy_label(task.policy), task.peg_mm, task.offset_mm[0],
                             task.offset_mm[1], task.trial, task.seed, trace=trace, **fields)

    def close(self) -> None:
        for env, _ in self._cache.values():
            env.close()
        self._cache.clear()


_WORKER: _Runner | None = None


def _init_worker(env_kwargs: dict[str, Any], single_thread_torch: bool) -> None:
    global _WORKER
    if single_thread_torch:  # DESIGN.md: 2 torch threads on 2 cores slow everything down
        import torch

        torch.set_num_threads(1)
    _WORKER = _Runner(env_kwargs)


def _run_in_worker(task: _Task) -> EpisodeResult:
    assert _WORKER is not None, "worker not initialised"
    return _WORKER.run(task)


class _RayRunner:
    """A Ray actor's state: one :class:`_Runner` (envs and policies built on first use)."""

    def __init__(self, env_kwargs: dict[str, Any], single_thread_torch: bool) -> None:
        _init_worker(env_kwargs, single_thread_torch)

    def run(self, task: _Task) -> EpisodeResult:
        return _run_in_worker(task)


def _run_on_ray(tasks: Sequence[_Task], env_kwargs: dict[str, Any], single_thread_torch: bool,
                actors: int, address: str | None, bar: _Progress) -> list[EpisodeResult]:
    """The tasks on ``actors`` Ray actors (0: one per cluster CPU), each fed one task at a
    time (``ray.util.ActorPool``); results in completion order."""
    from pih_gym.sweep.cluster import cluster_cpus, ray_session

    with ray_session(address) as ray:
        from ray.util import ActorPool

        count = min(actors or cluster_cpus(ray), len(tasks))
        remote = ray.remote(num_cpus=1)(_RayRunner)
        handles = [remote.remote(env_kwargs, single_thread_torch) for _ in range(count)]
        results: list[EpisodeResult] = []
        try:
            pool = ActorPool(handles)
            for result in pool.map_unordered(lambda actor, task: actor.run.remote(task), tasks):
                results.append(result)
                bar.update(result)
        finally:
            for handle in handles:
                ray.kill(handle)
    return results


class _Progress:
    """A one-line progress report on stderr."""

    def __init__(self, total: int, enabled: bool) -> None:
        self.total = total
        self.enabled = enabled
        self.done = 0
        self.successes = 0
        self.start = time.monotonic()

    def update(self, result: EpisodeResult) -> None:
        self.done += 1
        self.successes += result.success
        if not self.enabled:
            return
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
) -> list[EpisodeResult]:
    """Run every policy on every peg at every location of the grid, ``trials`` times.

    Args:
        policies: baseline names (:data:`pih_gym.policies.BASELINES`) or paths to SB3 models.
        pegs: peg diameters [mm] (:data:`PEG_ENV_IDS`).
        grid: a name in :data:`GRIDS`; ignored when ``locations`` is given.
        trials: episodes per location (the paper: 5). Without randomisation in ``env_kwargs``
            (sensor noise, friction range, …) the trials of a location are identical.
        seed: base of the per-episode seeds (:func:`episode_seed`).
        env_kwargs: env keyword overrides for every policy (on top of each policy's action
            mode; an ``action_mode`` here overrides it).
        workers: with ``backend="processes"``: processes (spawned; each builds its own envs), 1
            runs in this process; with ``backend="ray"``: Ray actors (each one CPU, its own
            envs), where 0 means one per CPU of the cluster.
        progress: one-line progress on stderr.
        locations: explicit hole errors ``(dx_mm, dy_mm)`` instead of the grid.
        record_location: the location whose first trial records a time series (``trace``);
            when it is not among the locations, the largest offset is recorded; None: none.
        backend: ``"processes"`` (local) or ``"ray"``: the same episodes (same seeds) on Ray
            actors, of a local instance or of the cluster at ``ray_address``
            (:func:`pih_gym.sweep.cluster.ray_session`; needs ``pih-gym[sweep]``). Model files
            must exist at the same path on every node.
        ray_address: an existing Ray cluster (``HEAD:6379``); None: a local instance.

    Returns the results ordered by policy, peg, location index, trial.
    """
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
        if peg not in PEG_ENV_IDS:
            raise ValueError(f"peg must be one of {sorted(PEG_ENV_IDS)} (mm), got {peg!r}")
    if backend == "ray":  # actors run elsewhere (another cwd, another node): absolute paths
        policies = [p if _is_baseline(p) else str(Path(p).resolve()) for p in policies]
    labels = [policy_label(p) for p in policies]
    if len(set(labels)) != len(labels):
        raise ValueError(f"policy names must be distinct, got {labels}")
    env_kwargs = dict(env_kwargs or {})
    check_policies(policies, pegs, env_kwargs)

    recorded = None
    if record_location is not None:
        wanted = (float(record_location[0]), float(record_location[1]))
        recorded = wanted if wanted in points else max(points, key=lambda p: math.hypot(*p))
    tasks = [
        _Task(str(policy), int(peg), index, point, trial, episode_seed(seed, index, trial),
              record=(point == recorded and trial == 0))
        for policy in policies for peg in pegs
        for index, point in enumerate(points) for trial in range(trials)
    ]
    order = {(t.policy, t.peg_mm, t.location_index, t.trial): i for i, t in enumerate(tasks)}
    bar = _Progress(len(tasks), progress)
    results: list[EpisodeResult] = []
    single_thread_torch = any(not _is_baseline(p) for p in policies)
    if backend == "ray":
        results = _run_on_ray(tasks, env_kwargs, single_thread_torch, workers, ray_address, bar)
    elif workers == 1:
        runner = _Runner(env_kwargs)
        try:
            for task in tasks:
                results.append(runner.run(task))
                bar.update(results[-1])
        finally:
            runner.close()
    else:
        context = multiprocessing.get_context("spawn")
        with context.Pool(min(workers, len(tasks)), initializer=_init_worker,
                          initargs=(env_kwargs, single_thread_torch)) as pool:
            for result in pool.imap_unordered(_run_in_worker, tasks, chunksize=1):
                results.append(result)
                bar.update(result)
    by_label = dict(zip(labels, (str(p) for p in policies), strict=True))
    results.sort(key=lambda r: order[(by_label[r.policy], r.peg_mm,
                                      points.index((r.dx_mm, r.dy_mm)), r.trial)])
    return results


def _is_baseline(policy: str | Path) -> bool:
    from pih_gym.policies import is_baseline

    return is_baseline(policy)


def check_policies(policies: Sequence[str | Path], pegs: Sequence[int],
                    env_kwargs: dict[str, Any]) -> None:
    """Fail before any episode runs: unknown names, missing files, bad env options, and
    baselines their action mode cannot express."""
    import gymnasium as gym

    import pih_gym  # noqa: F401
    from pih_gym.envs.config import PegInHoleConfig
    from pih_gym.policies import baseline_policy, policy_env_kwargs

    for policy in policies:
        kwargs = {**policy_env_kwargs(policy), **env_kwargs}
        for peg in pegs:
            config = PegInHoleConfig.from_kwargs(**{**gym.spec(PEG_ENV_IDS[peg]).kwargs,
                                                    **kwargs})
            if _is_baseline(policy):
                baseline_policy(str(policy), config)


# ----------------------------------------------------------------------------- writers
def write_results_csv(results: Iterable[EpisodeResult], path: str | Path) -> Path:
    """``results.csv`` with exactly :data:`CSV_COLUMNS` (insertion time empty on failure)."""
    path = Path(path)
    with path.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=CSV_COLUMNS)
        writer.writeheader()
        for result in results:
            writer.writerow(result.csv_row())
    return path


def read_results_csv(path: str | Path) -> list[EpisodeResult]:
    """Results back from a ``results.csv`` (without ``outcome`` and traces), e.g. to redraw the
    figures or merge runs with :func:`write_outputs`."""
    results = []
    with Path(path).open(newline="") as handle:
        for row in csv.DictReader(handle):
            time_s = row["insertion_time_s"]
            results.append(EpisodeResult(
                row["policy"], int(row["peg_mm"]), float(row["dx_mm"]), float(row["dy_mm"]),
                int(row["trial"]), int(row["seed"]), row["success"] == "1",
                float(time_s) if time_s else math.nan, float(row["max_force_n"]),
                float(row["final_lateral_error_mm"])))
    return results


def _groups(results: Sequence[EpisodeResult]) -> dict[tuple[str, int], list[EpisodeResult]]:
    groups: dict[tuple[str, int], list[EpisodeResult]] = {}
    for result in results:
        groups.setdefault((result.policy, result.peg_mm), []).append(result)
    return groups


def _axis_values(results: Sequence[EpisodeResult]) -> tuple[list[float], list[float]]:
    xs = sorted({r.dx_mm for r in results})
    ys = sorted({r.dy_mm for r in results}, reverse=True)
    return xs, ys


def _mean_std(values: Sequence[float]) -> str:
    if not values:
        return "—"
    if len(values) == 1:
        return f"{values[0]:.2f}"
    return f"{np.mean(values):.2f} ± {np.std(values, ddof=1):.2f}"


def _magnitude_bins(results: Sequence[EpisodeResult]) -> list[tuple[str, list[EpisodeResult]]]:
    """Results by offset magnitude: exact values (rounded to 0.01 mm) when there are at most
    six of them (the paper grid: 0, 5, 5√2 mm), else 1 mm bins."""
    exact = sorted({round(r.offset_mm, 2) for r in results})
    if len(exact) <= 6:
        return [(f"{m:g}", [r for r in results if round(r.offset_mm, 2) == m]) for m in exact]
    top = math.ceil(max(exact))
    bins = []
    for low in range(top):
        members = [r for r in results if low <= r.offset_mm < low + 1
                   or (low == top - 1 and r.offset_mm == top)]
        if members:
            bins.append((f"{low}–{low + 1}", members))
    return bins


def summary_tables(results: Sequence[EpisodeResult]) -> str:
    """The overview table: per policy and peg, successes and insertion time per magnitude."""
    groups = _groups(results)
    if not groups:
        return "(no results)\n"
    labels = [label for label, _ in _magnitude_bins(results)]
    head = ("| policy | peg | inserted | "
            + " | ".join(f"time @ {m} mm [s]" for m in labels) + " | peak force [N] |")
    lines = [head, "|" + "---|" * (4 + len(labels))]
    for (policy, peg), rows in groups.items():
        wins = sum(r.success for r in rows)
        times = []
        for _, members in _magnitude_bins(rows):
            ok = [r.insertion_time_s for r in members if r.success]
            times.append(_mean_std(ok))
        force = np.mean([r.max_force_n for r in rows])
        lines.append(f"| {policy} | {peg} mm | {wins}/{len(rows)} | " + " | ".join(times)
                     + f" | {force:.1f} |")
    return "\n".join(lines) + "\n"


def summary_markdown(results: Sequence[EpisodeResult], title: str = "Evaluation") -> str:
    """``summary.md``: the overview, then per policy and peg the success counts laid out as the
    grid (Fig. exp_sr), insertion time per offset magnitude (Fig. exp_time), peak force and the
    outcomes."""
    parts = [f"# {title}\n",
             "Hole position error (dx, dy) = true − nominal hole position. Insertion time from "
             "the start of the approach, successes only, mean ± sample std.\n",
             summary_tables(results)]
    for (policy, peg), rows in _groups(results).items():
        xs, ys = _axis_values(rows)
        wins = sum(r.success for r in rows)
        parts.append(f"## {policy}, {peg} mm peg: {wins}/{len(rows)} inserted\n")
        parts.append("Successes per location (rows dy, columns dx, mm):\n")
        table = ["| dy \\ dx | " + " | ".join(f"{x:g}" for x in xs) + " |",
                 "|" + "---|" * (len(xs) + 1)]
        for y in ys:
            cells = []
            for x in xs:
                here = [r for r in rows if r.dx_mm == x and r.dy_mm == y]
                cells.append(f"{sum(r.success for r in here)}/{len(here)}" if here else "")
            table.append(f"| {y:g} | " + " | ".join(cells) + " |")
        parts.append("\n".join(table) + "\n")
        timing = ["| offset [mm] | inserted | insertion time [s] | peak force [N] |",
                  "|---|---|---|---|"]
        for label, members in _magnitude_bins(rows):
            ok = [r.insertion_time_s for r in members if r.success]
            force = np.mean([r.max_force_n for r in members])
            timing.append(f"| {label} | {len(ok)}/{len(members)} | {_mean_std(ok)} | "
                          f"{force:.1f} |")
        parts.append("\n".join(timing) + "\n")
        outcomes: dict[str, int] = {}
        for r in rows:
            outcomes[r.outcome] = outcomes.get(r.outcome, 0) + 1
        lateral = [r.final_lateral_error_mm for r in rows if not r.success]
        counts = ", ".join(f"{n} {k}" for k, n in sorted(outcomes.items()) if k)
        if not counts:  # results read back from a results.csv carry no outcome
            counts = f"{sum(r.success for r in rows)} success, " \
                     f"{sum(not r.success for r in rows)} not inserted"
        note = counts
        if lateral:
            note += (f"; final lateral error of the failures {np.min(lateral):.2f}–"
                     f"{np.max(lateral):.2f} mm")
        parts.append(f"Outcomes: {note}. Mean peak force "
                     f"{np.mean([r.max_force_n for r in rows]):.1f} N.\n")
    return "\n".join(parts)


def _trace_csv(trace: dict[str, np.ndarray], path: Path) -> None:
    keys = list(trace)
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(keys)
        for i in range(len(trace[keys[0]])):
            writer.writerow([f"{trace[k][i]:.6g}" for k in keys])


def write_outputs(results: Sequence[EpisodeResult], out_dir: str | Path,
                  title: str = "Evaluation") -> dict[str, Path]:
    """Write ``results.csv``, ``summary.md``, heat maps and the recorded episodes into
    ``out_dir`` (created); returns name → path."""
    from pih_gym.plots import plot_episode, plot_success_heatmap, plot_success_overview

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = {"results": write_results_csv(results, out / "results.csv")}
    summary = out / "summary.md"
    summary.write_text(summary_markdown(results, title))
    paths["summary"] = summary
    panels = []
    policies = list(dict.fromkeys(r.policy for r in results))
    for (policy, peg), rows in _groups(results).items():
        locations = sorted({(r.dx_mm, r.dy_mm) for r in rows})
        wins = [sum(r.success for r in rows if (r.dx_mm, r.dy_mm) == p) for p in locations]
        totals = [sum(1 for r in rows if (r.dx_mm, r.dy_mm) == p) for p in locations]
        name = f"{_file_label(policy)}_{peg}mm"
        heading = f"{policy}, {peg} mm peg: {sum(wins)}/{sum(totals)} inserted"
        panels.append(((peg, policies.index(policy)),
                       (f"{policy}, {peg} mm: {sum(wins)}/{sum(totals)}", locations, wins,
                        totals)))
        paths[f"heatmap_{name}"] = plot_success_heatmap(
            locations, wins, totals, out / f"heatmap_{name}.png", heading)
        for r in rows:
            if r.trace is not None:
                stem = f"episode_{name}"
                outcome = (f"inserted at {r.insertion_time_s:.2f} s" if r.success
                           else r.outcome)
                plot_episode(r.trace, out / f"{stem}.png",
                             f"{policy}, {peg} mm peg, hole error ({r.dx_mm:g}, {r.dy_mm:g}) "
                             f"mm, trial {r.trial}: {outcome}",
                             insertion_time_s=r.insertion_time_s)
                _trace_csv(r.trace, out / f"{stem}.csv")
                paths[stem] = out / f"{stem}.png"
                break
    if panels:  # one row per peg, one column per policy
        ordered = [panel for _, panel in sorted(panels, key=lambda item: item[0])]
        paths["heatmaps"] = plot_success_overview(ordered, out / "heatmaps.png",
                                                  columns=len(policies))
    return paths
