"""Wall clock a training run needs to reach a baseline's success rate on the training distribution.

The training distribution is the env's own reset: the hole offset drawn uniformly from its
``hole_offset_half_range_m`` square (±5 mm) and every other randomisation of the config, the
env's horizon (15 s). :func:`baseline_training_success` runs a baseline policy (``analytic``,
``rcc``, …) on ``episodes`` such resets, seeded ``seed, seed + 1, …``; :func:`time_to_rate`
reads a run's training episodes (its ``Monitor`` files, :mod:`~pih_gym.training.curves`) and
returns the first agent step and wall second at which the rolling success rate over the last
``window`` episodes reaches a rate.

``python -m pih_gym.training.time_to_baseline RUN_DIR --out DIR [--episodes N] [--window W]``
measures the ``analytic`` design on the run's env id and env kwargs, writes
``DIR/time_to_baseline.json`` and ``DIR/time_to_baseline.png`` (the run's rolling success
against wall clock, the baseline's rate as a line) and prints the figure.
"""

from __future__ import annotations

import argparse
import functools
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np


class _BaselineEpisodes:
    """Worker of :func:`baseline_training_success`: one env and policy per process, one
    episode per task (its reset seed) → ``(seed, inserted, peak force [N])``."""

    def __init__(self, policy: str, env_id: str, env_kwargs: Mapping[str, Any]) -> None:
        import gymnasium as gym

        import pih_gym  # noqa: F401  (registers the ids in a fresh process)
        from pih_gym.policies import load_policy

        self.env = gym.make(env_id, **dict(env_kwargs))
        self.policy = load_policy(policy, self.env)

    def run(self, seed: int) -> tuple[int, bool, float]:
        from pih_gym.evaluation.episode import run_episode

        fields, _ = run_episode(self.env, self.policy, None, seed)  # the env's own hole error
        return seed, fields["success"], fields["max_force_n"]


def baseline_training_success(policy: str, env_id: str, env_kwargs: Mapping[str, Any] | None,
                              episodes: int, seed: int = 0, processes: int = 2
                              ) -> dict[str, Any]:
    """Success rate of baseline ``policy`` on ``episodes`` resets of ``env_id`` (``env_kwargs``
    plus the baseline's own interface keywords) seeded ``seed + i``, on ``processes`` spawned
    processes: ``{"policy", "episodes", "successes", "success_rate", "ci95",
    "seeds": [first, last], "peak_force_n": {median, p95, max}}``, ``ci95`` the Wilson
    interval."""
    from pih_gym.execution import run_in_processes
    from pih_gym.policies import is_baseline, policy_env_kwargs

    if not is_baseline(policy):
        raise ValueError(f"{policy!r} is not a baseline policy")
    if not isinstance(episodes, int) or isinstance(episodes, bool) or episodes < 1:
        raise ValueError(f"episodes must be an integer >= 1, got {episodes!r}")
    kwargs = {**dict(env_kwargs or {}), **policy_env_kwargs(policy)}
    worker = functools.partial(_BaselineEpisodes, policy, env_id, kwargs)
    results = sorted(run_in_processes(worker, [seed + i for i in range(episodes)], processes,
                                      single_thread_torch=True))
    successes = sum(ok for _, ok, _ in results)
    peaks = np.array([peak for _, _, peak in results])
    return {"policy": policy, "env_id": env_id, "env_kwargs": kwargs, "episodes": episodes,
            "successes": successes, "success_rate": successes / episodes,
            "ci95": wilson_interval(successes, episodes), "seeds": [seed, seed + episodes - 1],
            "peak_force_n": {"median": float(np.median(peaks)),
                             "p95": float(np.percentile(peaks, 95)),
                             "max": float(peaks.max())}}


def wilson_interval(successes: int, trials: int, z: float = 1.96) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (95 % for ``z`` = 1.96)."""
    if trials < 1:
        raise ValueError(f"trials must be >= 1, got {trials!r}")
    p = successes / trials
    centre = (p + z * z / (2 * trials)) / (1 + z * z / trials)
    half = z * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / \
        (1 + z * z / trials)
    return max(0.0, centre - half), min(1.0, centre + half)


@dataclass(frozen=True)
class TimeToRate:
    """When a run's rolling training success first reached ``rate`` (None: never)."""

    rate: float
    window: int
    agent_steps: int | None
    wall_s: float | None
    episodes: int | None
    final_rolling_success: float
    run_agent_steps: int
    run_wall_s: float


def time_to_rate(run_dir: str | Path, rate: float, window: int = 100) -> TimeToRate:
    """The first training episode of ``run_dir`` at whose end the success rate of the last
    ``window`` episodes (a full window) is at least ``rate``: its agent step and its wall time
    since the run started (invocations laid end to end, the gaps between them left out)."""
    from pih_gym.training.curves import load_curves, rolling_mean

    curves = load_curves(run_dir)
    if curves.train_timesteps.size == 0:
        raise FileNotFoundError(f"{run_dir} has no training episodes in its Monitor files")
    rolling = rolling_mean(curves.train_success, window)
    full = np.arange(rolling.size) >= window - 1
    hits = np.flatnonzero(full & (rolling >= rate))
    first = int(hits[0]) if hits.size else None
    return TimeToRate(
        rate=float(rate), window=window,
        agent_steps=None if first is None else int(curves.train_timesteps[first]),
        wall_s=None if first is None else float(curves.train_wall_s[first]),
        episodes=None if first is None else first + 1,
        final_rolling_success=float(rolling[-1]),
        run_agent_steps=int(curves.train_timesteps[-1]),
        run_wall_s=float(curves.train_wall_s[-1]))


def plot_time_to_rate(run_dir: str | Path, result: TimeToRate, baseline_label: str,
                      path: str | Path, title: str | None = None) -> Path:
    """The run's rolling training success against wall clock (full windows), the baseline's
    rate as a line and the crossing marked."""
    from pih_gym.plots import pyplot
    from pih_gym.training.curves import load_curves, rolling_mean

    curves = load_curves(run_dir)
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 4.5), layout="constrained")
    full = slice(result.window - 1, None)  # full windows only, as time_to_rate counts
    ax.plot(curves.train_wall_s[full] / 60,
            rolling_mean(curves.train_success, result.window)[full],
            label=f"training success, last {result.window} episodes")
    ax.axhline(result.rate, color="0.3", linestyle="--", linewidth=1,
               label=f"{baseline_label}: {result.rate:.2f}")
    if result.wall_s is not None:
        ax.axvline(result.wall_s / 60, color="C3", linewidth=1,
                   label=f"reached after {result.wall_s / 60:.1f} min "
                         f"({result.agent_steps:,} agent steps)")
    ax.set(xlabel="wall clock [min]", ylabel="success rate", ylim=(-0.03, 1.03),
           title=title or f"{Path(run_dir).name}: time to the baseline's training success")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def main(argv: Sequence[str] | None = None) -> int:
    from pih_gym.cli import HelpFormatter
    from pih_gym.training.config import TrainConfig

    parser = argparse.ArgumentParser(prog="python -m pih_gym.training.time_to_baseline",
                                     description=__doc__.split("\n\n")[0],
                                     formatter_class=HelpFormatter)
    parser.add_argument("run", type=Path, help="training run directory (pih-gym train --out)")
    parser.add_argument("--out", type=Path, required=True, help="directory for JSON and PNG")
    parser.add_argument("--policy", default="analytic", help="the baseline")
    parser.add_argument("--episodes", type=int, default=200,
                        help="baseline episodes on the training distribution")
    parser.add_argument("--seed", type=int, default=10_000,
                        help="first reset seed of the baseline's episodes")
    parser.add_argument("--window", type=int, default=100,
                        help="training episodes in the rolling success rate")
    parser.add_argument("--processes", type=int, default=2)
    args = parser.parse_args(argv)
    config = TrainConfig.load(args.run)
    baseline = baseline_training_success(args.policy, config.env_id, config.env_kwargs,
                                         args.episodes, args.seed, args.processes)
    result = time_to_rate(args.run, baseline["success_rate"], args.window)
    args.out.mkdir(parents=True, exist_ok=True)
    record = {"run": str(args.run), "baseline": baseline, "time_to_rate": asdict(result)}
    (args.out / "time_to_baseline.json").write_text(json.dumps(record, indent=1))
    plot_time_to_rate(args.run, result, f"{args.policy} on the training distribution",
                      args.out / "time_to_baseline.png")
    reached = "never reached" if result.wall_s is None else \
        f"reached after {result.wall_s / 60:.1f} min, {result.agent_steps:,} agent steps"
    print(f"{args.policy}: {baseline['successes']}/{baseline['episodes']} on the training "
          f"distribution; {args.run.name}: {reached} (final rolling success "
          f"{result.final_rolling_success:.2f})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
