"""The cost of each env version: v2 and v1 against v0 in one run (``pih-gym bench
--versions``).

For each peg, v0 (``PegInHole-v0``: 36 rim pads, every peg geom paired with every plate geom)
and v1 (``PegInHole-v1``: pads over the whole face, each paired with the plate surface under it,
the side pairs culled per tick; ``docs/fidelity/parts.md``) and v2 (``PegInHole-v2``: v1's
parts under the experiment's readings, a 30 mm press and the drop-in detector,
``docs/fidelity/readings.md``) are timed in alternating windows of the same process, so that
load on the machine shifts them alike:

* ``env`` — ``env.step`` with the analytic policy from a plate landing (hole 5 mm off on x) and
  from a diagonal one (−5, −5 mm), where a pressed crescent carries the most pads: agent steps
  per CPU second;
* ``training`` — PPO (the shipped hyperparameters, rollout shortened) learning on the batched
  vector env of 16 in this process: agent steps per CPU second of ``model.learn``.

Figures are CPU time of this process (``time.process_time``), medians of the windows; the
ratios ``v1_over_v0``, ``v2_over_v0`` and ``v2_over_v1`` are what to read.
"""

from __future__ import annotations

import json
import statistics
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

VERSIONS = (0, 1, 2)
#: (numerator, denominator) of each reported ratio.
RATIOS = ((1, 0), (2, 0), (2, 1))
LANDINGS_MM = {"plate": (5.0, 0.0), "diagonal": (-5.0, -5.0)}


def _env_window(env: Any, policy: Any, offset_mm: tuple[float, float], steps: int,
                seed: int) -> float:
    """CPU seconds per agent step over ``steps`` steps of one episode from ``offset_mm``."""
    offset = (1e-3 * offset_mm[0], 1e-3 * offset_mm[1])
    obs, _ = env.reset(seed=seed, options={"hole_offset": offset})
    start = time.process_time()
    for _ in range(steps):
        obs, _, terminated, truncated, _ = env.step(policy.predict(obs)[0])
        if terminated or truncated:
            obs, _ = env.reset(seed=seed + 1, options={"hole_offset": offset})
    return (time.process_time() - start) / steps


def measure_env_versions(peg_mm: int, steps: int, repeats: int) -> dict[str, Any]:
    """Agent steps per CPU second of each version at each landing, alternating windows."""
    import gymnasium as gym

    import pih_gym  # noqa: F401  (registers the ids)
    from pih_gym.envs.registry import env_id_for_peg
    from pih_gym.policies import load_policy

    envs = {v: gym.make(env_id_for_peg(peg_mm, v), max_episode_s=60.0) for v in VERSIONS}
    policies = {v: load_policy("analytic", env) for v, env in envs.items()}
    out: dict[str, Any] = {}
    for landing, offset in LANDINGS_MM.items():
        times: dict[int, list[float]] = {v: [] for v in VERSIONS}
        for repeat in range(repeats + 1):
            for v in VERSIONS:
                seconds = _env_window(envs[v], policies[v], offset, steps, seed=repeat)
                if repeat:  # the first round warms up (compilation, caches)
                    times[v].append(seconds)
        figures = {f"v{v}_agent_steps_per_s": 1.0 / statistics.median(times[v])
                   for v in VERSIONS}
        for a, b in RATIOS:
            figures[f"v{a}_over_v{b}"] = (figures[f"v{a}_agent_steps_per_s"]
                                          / figures[f"v{b}_agent_steps_per_s"])
        out[landing] = figures
    for env in envs.values():
        env.close()
    return out


def _training_window(env_id: str, agent_steps: int, n_envs: int, seed: int) -> float:
    """CPU seconds per agent step of PPO learning ``agent_steps`` on a batched env of
    ``n_envs`` (fresh model and envs)."""
    from stable_baselines3.common.vec_env import VecNormalize

    from pih_gym.envs.registry import env_config
    from pih_gym.training.config import algo_class, algo_kwargs, normalize_kwargs
    from pih_gym.training.envs import make_layout_vec_env
    from pih_gym.training.throughput import algo_hyperparams

    hp = algo_hyperparams("ppo", n_envs, rollout_samples=min(2048, agent_steps),
                          learning_starts=0, quick=False)
    venv = make_layout_vec_env("batched", env_id, {}, n_envs,
                               env_config(env_id, {}).max_episode_steps, None, workers=1)
    norm = normalize_kwargs("ppo", hp)
    env = VecNormalize(venv, **norm) if norm is not None else venv
    venv.seed(seed)
    model = algo_class("ppo")(env=env, seed=seed, device="cpu", verbose=0,
                              **algo_kwargs("ppo", hp))
    start = time.process_time()
    model.learn(agent_steps)
    seconds = (time.process_time() - start) / max(1, int(model.num_timesteps))
    env.close()
    return seconds


def measure_training_versions(peg_mm: int, agent_steps: int, repeats: int,
                              n_envs: int = 16) -> dict[str, Any]:
    """PPO training agent steps per CPU second of each version, alternating runs (after one
    untimed round of each)."""
    import torch

    from pih_gym.envs.registry import env_id_for_peg

    torch.set_num_threads(1)
    times: dict[int, list[float]] = {v: [] for v in VERSIONS}
    for repeat in range(repeats + 1):
        for v in VERSIONS:
            seconds = _training_window(env_id_for_peg(peg_mm, v), agent_steps, n_envs,
                                       seed=repeat)
            if repeat:  # the first round warms up
                times[v].append(seconds)
    figures: dict[str, Any] = {f"v{v}_training_steps_per_s": 1.0 / statistics.median(times[v])
                               for v in VERSIONS}
    for a, b in RATIOS:
        figures[f"v{a}_over_v{b}"] = (figures[f"v{a}_training_steps_per_s"]
                                      / figures[f"v{b}_training_steps_per_s"])
    return figures


def run(quick: bool = False, pegs: tuple[int, ...] = (20, 30)) -> dict[str, Any]:
    """Every figure of the module docstring; ``quick``: tiny budgets (for tests)."""
    steps, repeats, train_steps = (5, 1, 64) if quick else (200, 3, 4096)
    result: dict[str, Any] = {"quick": quick, "env_steps_per_window": steps,
                              "repeats": repeats, "training_agent_steps": train_steps,
                              "pegs": {}}
    for peg in pegs:
        result["pegs"][str(peg)] = {
            "env": measure_env_versions(peg, steps, repeats),
            "training": measure_training_versions(peg, train_steps, max(1, repeats - 1)),
        }
    return result


def format_table(result: dict[str, Any]) -> str:
    """One row per (peg, figure): each version's steps per CPU second and every ratio."""
    head = ["peg", "figure", *(f"v{v} [steps/s]" for v in VERSIONS),
            *(f"v{a} / v{b}" for a, b in RATIOS)]
    lines = ["| " + " | ".join(head) + " |", "|---" * len(head) + "|"]

    def row(peg: str, label: str, figures: dict[str, Any], unit: str) -> str:
        cells = [f"{peg} mm", label, *(f"{figures[f'v{v}_{unit}']:.0f}" for v in VERSIONS),
                 *(f"{figures[f'v{a}_over_v{b}']:.2f}" for a, b in RATIOS)]
        return "| " + " | ".join(cells) + " |"

    for peg, figures in result["pegs"].items():
        for landing, f in figures["env"].items():
            lines.append(row(peg, f"env.step, {landing} landing", f, "agent_steps_per_s"))
        lines.append(row(peg, "PPO training, batched 16", figures["training"],
                         "training_steps_per_s"))
    return "\n".join(lines)


def main(out: str | None, quick: bool,
         printer: Callable[[str], None] = print) -> dict[str, Any]:
    """Run, print the table, write ``out`` (JSON) when given."""
    result = run(quick=quick)
    printer(format_table(result))
    if out:
        Path(out).write_text(json.dumps(result, indent=1) + "\n")
    return result
