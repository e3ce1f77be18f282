"""Where one physics step's time goes on v0 and v1: MuJoCo's own timers over 40 agent steps
(4,000 physics steps) of the analytic design with the 20 mm face pressed and hunting at the
5√2 mm diagonal (after 60 agent steps = 3 s), and the CPU time of an agent step.

    python docs/benchmark_versions/step_profile.py     # writes step_profile.json beside it

CPU time of one process; on a loaded machine read the ratios, not the microseconds.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from pathlib import Path

import gymnasium as gym
import mujoco
import numpy as np

import pih_gym  # noqa: F401  (registers the env ids)
from pih_gym.policies import load_policy

HERE = Path(__file__).resolve().parent
TIMERS = ("STEP", "POSITION", "CONSTRAINT", "POS_COLLISION", "POS_MAKE")
SETTLE_STEPS = 60
MEASURED_STEPS = 40


def pressed_at_the_diagonal(version: int, configure: Callable[[mujoco.MjModel], None] | None
                            = None) -> tuple[gym.Env, np.ndarray]:
    """The 20 mm env of ``version`` with the analytic design pressed and hunting at the 5√2 mm
    diagonal (``SETTLE_STEPS`` agent steps from seed 3), and the design's action; ``configure``
    changes the MuJoCo model before the settling steps."""
    env = gym.make(f"pih_gym/PegInHole-v{version}", max_episode_s=60.0)
    policy = load_policy("analytic", env)
    obs, _ = env.reset(seed=3, options={"hole_offset": (-0.005, -0.005)})
    action, _ = policy.predict(obs)
    if configure is not None:
        configure(env.unwrapped.loop.plant.model)
    for _ in range(SETTLE_STEPS):
        env.step(action)
    return env, action


def profile(version: int) -> dict[str, float | int]:
    env, action = pressed_at_the_diagonal(version)
    plant = env.unwrapped.loop.plant
    data = plant.data
    for timer in data.timer:
        timer.duration, timer.number = 0.0, 0
    start = time.process_time()
    for _ in range(MEASURED_STEPS):
        env.step(action)
    cpu_s = time.process_time() - start
    row: dict[str, float | int] = {"agent_step_cpu_ms": 1e3 * cpu_s / MEASURED_STEPS,
                                   "contacts": int(data.ncon), "constraint_rows": int(data.nefc)}
    for name in TIMERS:
        timer = data.timer[int(getattr(mujoco.mjtTimer, f"mjTIMER_{name}"))]
        row[f"{name.lower()}_us"] = 1e6 * timer.duration / max(1, timer.number)
    env.close()
    return row


def main() -> int:
    rows = {f"v{version}": profile(version) for version in (0, 1)}
    (HERE / "step_profile.json").write_text(json.dumps(rows, indent=1) + "\n")
    print(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
