"""Soak test: many episodes of random actions across both pegs and every action mode.

``python -m pih_gym.soak --episodes 10000 --out soak.json`` (or ``pih-gym soak``) cycles through
one long-lived env per (env id, action mode) — 2 pegs × 4 modes — resetting each again and again.
Each round over the cases uses one of :data:`EPISODE_KINDS` in turn: two rounds of random
actions, uniform in [-1.5, 1.5] (out of range on purpose: clipped); one held at the mode's
designed baseline K (the analytic design; the symmetric design in the ``symmetric`` mode), which
inserts, hunts and stalls as in the evaluation; one held at a corner of the action box (every
entry ±1) — the extremes of every mode. It reports

* ``crashes``: exceptions out of ``reset``/``step`` (must be 0; the traceback of the first few is
  kept, and the env is rebuilt so the soak goes on),
* ``nan_observations``: observations with a NaN or inf, or outside the observation space (0),
* ``divergences``: episodes that ended with ``info["diverged"]`` (allowed; they are counted),
* ``unflagged_blowups``: episodes without that flag whose peak tip force exceeds
  :data:`BLOWUP_FORCE_N` or whose info holds a non-finite number (must be 0: a blow-up the
  plant did not flag),
* MuJoCo warnings summed over all episodes, terminations by kind,
* resident memory at the start (after the envs are built and one episode ran in each) and at
  the end, and its growth (target < 50 MB).

Episodes are short so that 10,000 of them fit in well under an hour: they start 0.5 mm above the
nominal surface (``start_height_m``; the env's default is 2 mm), so the peg lands after ~0.1 s,
and last ``max_episode_s`` = 0.5 s (10 agent steps, ~0.4 s of them in contact). At the env's
5 mm/s the command is then only ~2 mm past the surface (light contact); ``approach_speed_m_s``
0.04 drives it to ΔL = 20 mm within the episode: hard impacts and large forces. Full-length
episodes (the env's own start height and horizon: ``--max-episode-s 15 --start-height-m 0.002``)
go through the approach, the search on the plate, insertion and hunting.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import logging
import time
import traceback
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pih_gym.envs.registry import ENV_IDS, ENV_VERSIONS, env_config

logger = logging.getLogger(__name__)

EPISODE_KINDS = ("random", "random", "designed", "corner")
"""The cycle of episode kinds, one per round over the (env id, action mode) cases
(:func:`episode_kind`), so that every case sees every kind."""

BLOWUP_FORCE_N = 1e4
MAX_BLOWUP_RECORDS = 20
"""Peak tip force [N] no unflagged episode reaches. A stiff metal contact hit by an extreme K
gives impacts of a few kN for a few ms (measured: 7.0 kN at most over 1,000 full-length
episodes, ``docs/reliability/``); the step-averaged force limit (100 N) ends such episodes."""


def episode_kind(index: int, cases: int) -> str:
    """Kind of episode ``index`` when episodes go round-robin over ``cases`` cases: round
    ``index // cases`` uses ``EPISODE_KINDS[round % 4]``."""
    return EPISODE_KINDS[(index // cases) % len(EPISODE_KINDS)]


@dataclass
class SoakReport:
    """What a soak run counted. ``rss_*`` in MB (resident set size, from /proc)."""

    episodes: int = 0
    agent_steps: int = 0
    crashes: int = 0
    nan_observations: int = 0
    divergences: int = 0
    unflagged_blowups: int = 0
    successes: int = 0
    failures: int = 0
    truncations: int = 0
    mujoco_warnings: dict[str, int] = field(default_factory=dict)
    episodes_per_case: dict[str, int] = field(default_factory=dict)
    episodes_per_kind: dict[str, int] = field(default_factory=dict)
    peak_force_n: float = 0.0
    """Largest ``info["max_force_n"]`` over the unflagged episodes [N]."""
    rss_start_mb: float = 0.0
    rss_end_mb: float = 0.0
    wall_s: float = 0.0
    crash_tracebacks: list[str] = field(default_factory=list)
    blowups: list[dict[str, Any]] = field(default_factory=list)
    """The first :data:`MAX_BLOWUP_RECORDS` unflagged blow-ups: episode index, case, kind,
    reset seed, agent steps, the peak force [N] and the first step whose peak passed
    :data:`BLOWUP_FORCE_N`, and how the episode ended."""
    settings: dict[str, Any] = field(default_factory=dict)

    @property
    def rss_growth_mb(self) -> float:
        return self.rss_end_mb - self.rss_start_mb

    def to_dict(self) -> dict[str, Any]:
        return {**dataclasses.asdict(self), "rss_growth_mb": self.rss_growth_mb}

    def table(self) -> str:
        rows = [
            ("episodes", self.episodes), ("agent steps", self.agent_steps),
            ("crashes", self.crashes), ("NaN / out-of-bounds observations", self.nan_observations),
            ("divergences", self.divergences),
            ("unflagged blow-ups", self.unflagged_blowups),
            ("peak tip force [N]", f"{self.peak_force_n:.0f}"),
            ("episodes per kind", json.dumps(self.episodes_per_kind)),
            ("successes", self.successes),
            ("failures", self.failures), ("truncations", self.truncations),
            ("MuJoCo warnings", json.dumps(self.mujoco_warnings) or "{}"),
            ("RSS start / end [MB]", f"{self.rss_start_mb:.1f} / {self.rss_end_mb:.1f}"),
            ("RSS growth [MB]", f"{self.rss_growth_mb:+.1f}"),
            ("wall time [s]", f"{self.wall_s:.0f}"),
        ]
        width = max(len(name) for name, _ in rows)
        return "\n".join(f"{name:<{width}}  {value}" for name, value in rows)


def resident_memory_mb() -> float:
    """This process's current resident set size [MB] (Linux /proc; peak RSS elsewhere)."""
    try:
        with open("/proc/self/statm") as handle:
            pages = int(handle.read().split()[1])
        import os

        return pages * os.sysconf("SC_PAGE_SIZE") / 2**20
    except (OSError, ValueError, IndexError):
        import resource

        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def _make_env(env_id: str, mode: str, max_episode_s: float, start_height_m: float,
              approach_speed_m_s: float):
    import gymnasium as gym

    import pih_gym  # noqa: F401  (registers the ids)

    kwargs = {"action_mode": mode, "max_episode_s": max_episode_s,
              "start_height_m": start_height_m, "approach_speed_m_s": approach_speed_m_s}
    env_config(env_id, kwargs)  # refuses an unknown id or a bad value before anything runs
    return gym.make(env_id, **kwargs)  # the episode lasts max_episode_s (envs.registry)


def _random_action(rng: np.random.Generator, size: int, corner: bool) -> np.ndarray:
    if corner:
        return rng.choice([-1.0, 1.0], size=size).astype(np.float32)
    return rng.uniform(-1.5, 1.5, size=size).astype(np.float32)


def _designed_policy(env: Any) -> Any:
    """The mode's designed baseline: ``symmetric`` in the symmetric mode, else ``analytic``."""
    from pih_gym.policies import baseline_policy

    config = env.unwrapped.config
    name = "symmetric" if config.action.mode == "symmetric" else "analytic"
    return baseline_policy(name, config)


def blew_up(info: dict[str, Any]) -> bool:
    """A peak force above :data:`BLOWUP_FORCE_N` or a non-finite state number in ``info``
    (:data:`STATE_INFO_KEYS`)."""
    if not info["max_force_n"] <= BLOWUP_FORCE_N:
        return True
    return not all(np.all(np.isfinite(np.asarray(info[key], dtype=float)))
                   for key in STATE_INFO_KEYS)


STATE_INFO_KEYS = ("max_force_n", "lateral_error_m", "insertion_depth_m", "sim_time_s",
                   "stiffness", "stiffness_eigenvalues")
"""The ``info`` entries that describe the simulated state and must be finite."""


def soak(
    episodes: int,
    *,
    seed: int = 0,
    max_episode_s: float = 0.5,
    start_height_m: float = 0.0005,
    approach_speed_m_s: float = 0.005,
    env_ids: tuple[str, ...] = ENV_IDS,
    modes: tuple[str, ...] | None = None,
    progress_every: int = 0,
) -> SoakReport:
    """Run ``episodes`` episodes round-robin over (env id, action mode), one kind per round
    (:func:`episode_kind`)."""
    from pih_gym.envs.actions import ACTION_MODES

    if not isinstance(episodes, int) or episodes < 1:
        raise ValueError(f"episodes must be an integer >= 1, got {episodes!r}")
    modes = tuple(modes or ACTION_MODES)
    unknown = [m for m in modes if m not in ACTION_MODES]
    if unknown:
        raise ValueError(f"unknown action mode(s) {unknown}; choose from {ACTION_MODES}")
    cases = [(env_id, mode) for env_id in env_ids for mode in modes]
    rng = np.random.default_rng(seed)
    report = SoakReport(settings={"episodes": episodes, "seed": seed,
                                  "max_episode_s": max_episode_s,
                                  "start_height_m": start_height_m,
                                  "approach_speed_m_s": approach_speed_m_s, "cases": cases})
    warnings: Counter[str] = Counter()
    per_case: Counter[str] = Counter()
    per_kind: Counter[str] = Counter()
    settings = (max_episode_s, start_height_m, approach_speed_m_s)
    envs = {case: _make_env(*case, *settings) for case in cases}
    designed = {case: _designed_policy(env) for case, env in envs.items()}
    start = time.perf_counter()
    for index in range(episodes):
        case = cases[index % len(cases)]
        env = envs[case]
        kind = episode_kind(index, len(cases))
        try:
            reset_seed = int(rng.integers(2**31))
            obs, info = env.reset(seed=reset_seed)
            report.nan_observations += _bad_observation(env, obs)
            done = False
            steps = 0
            first_spike = None
            while not done:
                if kind == "designed":
                    action, _ = designed[case].predict(obs)
                else:
                    action = _random_action(rng, env.action_space.shape[0], kind == "corner")
                obs, _, terminated, truncated, info = env.step(action)
                report.agent_steps += 1
                steps += 1
                if first_spike is None and not info["step_peak_force_n"] <= BLOWUP_FORCE_N:
                    first_spike = steps
                report.nan_observations += _bad_observation(env, obs)
                done = terminated or truncated
            report.successes += bool(info["is_success"])
            report.failures += bool(info.get("failure", False))
            report.truncations += bool(truncated and not terminated)
            report.divergences += bool(info["diverged"])
            if not info["diverged"] and blew_up(info):
                report.unflagged_blowups += 1
                if len(report.blowups) < MAX_BLOWUP_RECORDS:
                    report.blowups.append({
                        "index": index, "case": list(case), "kind": kind,
                        "reset_seed": reset_seed, "steps": steps,
                        "peak_force_n": float(info["max_force_n"]),
                        "first_step_over": first_spike, "success": bool(info["is_success"]),
                        "failure": bool(info.get("failure", False)),
                        "truncated": bool(truncated and not terminated)})
            if not info["diverged"]:
                report.peak_force_n = max(report.peak_force_n, float(info["max_force_n"]))
            warnings.update(info["mujoco_warnings"])
        except Exception:  # a soak counts every crash and goes on
            report.crashes += 1
            if len(report.crash_tracebacks) < 5:
                report.crash_tracebacks.append(f"{case}: {traceback.format_exc()}")
            env.close()
            envs[case] = _make_env(*case, *settings)
        report.episodes += 1
        per_case[f"{case[0]} {case[1]}"] += 1
        per_kind[kind] += 1
        if index + 1 == len(cases):  # every env built and run once: the memory baseline
            report.rss_start_mb = resident_memory_mb()
        if progress_every and (index + 1) % progress_every == 0:
            rate = (index + 1) / (time.perf_counter() - start)
            logger.info("%d/%d episodes (%.1f/s), crashes %d, NaN %d, divergences %d, RSS %.0f MB",
                        index + 1, episodes, rate, report.crashes, report.nan_observations,
                        report.divergences, resident_memory_mb())
    if report.rss_start_mb == 0.0:
        report.rss_start_mb = resident_memory_mb()
    report.rss_end_mb = resident_memory_mb()
    report.wall_s = time.perf_counter() - start
    report.mujoco_warnings = dict(warnings)
    report.episodes_per_case = dict(per_case)
    report.episodes_per_kind = dict(per_kind)
    for env in envs.values():
        env.close()
    return report


def _bad_observation(env, obs: np.ndarray) -> int:
    return int(not (np.all(np.isfinite(obs)) and env.observation_space.contains(obs)))


def main(argv: list[str] | None = None) -> int:
    from pih_gym.cli import HelpFormatter

    parser = argparse.ArgumentParser(prog="python -m pih_gym.soak", description=__doc__,
                                     formatter_class=HelpFormatter)
    add_arguments(parser)
    return run(parser.parse_args(argv))


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--episodes", type=int, default=10_000,
                        help="episodes in all, cycled over the env ids (both pegs of each "
                             "version) x 4 action modes")
    parser.add_argument("--seed", type=int, default=0,
                        help="seed of the actions and of the first reset")
    parser.add_argument("--max-episode-s", type=float, default=0.5,
                        help="simulated seconds per episode: short on purpose (10 agent steps; "
                             "the env's own default is 15 s), so 10,000 episodes fit in well "
                             "under an hour")
    parser.add_argument("--start-height-m", type=float, default=0.0005,
                        help="start of the tip above the nominal surface [m] (the env's "
                             "default: 0.002), so the peg lands after ~0.1 s")
    parser.add_argument("--approach-speed-m-s", type=float, default=0.005,
                        help="speed of the vertical command [m/s]; 0.04 drives the command to "
                             "ΔL within the 0.5 s episode (hard impacts, large forces)")
    parser.add_argument("--progress-every", type=int, default=500,
                        help="print a progress line every this many episodes")
    parser.add_argument("--out", type=Path, default=None,
                        help="write the report as JSON here (default: print it only)")
    parser.add_argument("--env-version", type=int, choices=ENV_VERSIONS, default=None,
                        help="soak only the two pegs of this env version (default: every "
                             "registered id)")


def run(args: argparse.Namespace) -> int:
    """Soak from parsed arguments; exit status 1 if anything crashed, a NaN was seen or an
    unflagged blow-up happened."""
    from pih_gym.envs.registry import env_id_for_peg

    version = getattr(args, "env_version", None)
    env_ids = ENV_IDS if version is None else tuple(env_id_for_peg(peg, version)
                                                    for peg in (20, 30))
    report = soak(args.episodes, seed=args.seed, max_episode_s=args.max_episode_s,
                  start_height_m=args.start_height_m,
                  approach_speed_m_s=args.approach_speed_m_s, progress_every=args.progress_every,
                  env_ids=env_ids)
    print(report.table())
    for text in report.crash_tracebacks:
        print(text)
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(report.to_dict(), indent=1) + "\n")
    return int(report.crashes > 0 or report.nan_observations > 0
               or report.unflagged_blowups > 0)


if __name__ == "__main__":
    raise SystemExit(main())
