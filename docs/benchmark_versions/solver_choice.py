"""Whether another MuJoCo solver setting buys v1's time back: each candidate's CPU time per
agent step in the closed loop (the analytic design pressed and hunting at the 5√2 mm diagonal
after 3 s, windows alternating in one process), and on 12 states saved from that episode its
accelerations' error against a tight reference (Newton to tolerance 1e-15, 200 iterations):
the candidate's physics is v1's only if its error is no larger than v1's own solver's (the
pressed state is ``step_profile.py``'s). Then the fastest candidate as accurate as v1 (CG at
1e-8) under random actions, training's regime, on both pegs.

    python docs/benchmark_versions/solver_choice.py     # writes solver_choice.json beside it

CPU time of one process; on a loaded machine read the ratios, not the milliseconds.
"""

from __future__ import annotations

import json
import statistics
import time
from pathlib import Path

import gymnasium as gym
import mujoco
import numpy as np
from step_profile import pressed_at_the_diagonal  # this folder's (the script's own path)

import pih_gym  # noqa: F401  (registers the env ids)

HERE = Path(__file__).resolve().parent
#: name → (solver, cone, tolerance); None: the env's own.
CANDIDATES = {
    "v1 (Newton, elliptic, 1e-8)": None,
    "CG, elliptic, 1e-8": (mujoco.mjtSolver.mjSOL_CG, mujoco.mjtCone.mjCONE_ELLIPTIC, 1e-8),
    "CG, elliptic, 1e-10": (mujoco.mjtSolver.mjSOL_CG, mujoco.mjtCone.mjCONE_ELLIPTIC, 1e-10),
    "CG, elliptic, 1e-12": (mujoco.mjtSolver.mjSOL_CG, mujoco.mjtCone.mjCONE_ELLIPTIC, 1e-12),
    "Newton, pyramidal, 1e-8": (mujoco.mjtSolver.mjSOL_NEWTON,
                                mujoco.mjtCone.mjCONE_PYRAMIDAL, 1e-8),
}
STATE = mujoco.mjtState.mjSTATE_INTEGRATION
WINDOW_STEPS, REPEATS = 20, 5


def _episode(version: int, setting: tuple | None):
    """:func:`step_profile.pressed_at_the_diagonal` with the candidate's solver settings."""
    def configure(model: mujoco.MjModel) -> None:
        if setting is not None:
            model.opt.solver, model.opt.cone, model.opt.tolerance = setting

    return pressed_at_the_diagonal(version, configure)


def closed_loop_ms() -> dict[str, float]:
    """CPU ms per agent step of each candidate and of v0, median of alternating windows."""
    runs = {"v0": _episode(0, None)} | {name: _episode(1, s) for name, s in CANDIDATES.items()}
    times: dict[str, list[float]] = {name: [] for name in runs}
    for _ in range(REPEATS):
        for name, (env, action) in runs.items():
            start = time.process_time()
            for _ in range(WINDOW_STEPS):
                env.step(action)
            times[name].append(1e3 * (time.process_time() - start) / WINDOW_STEPS)
    return {name: statistics.median(t) for name, t in times.items()}


def accuracy() -> dict[str, float]:
    """Each candidate's largest |qacc − reference| over 12 saved states, relative to the
    reference's largest |qacc|."""
    env, action = _episode(1, None)
    model, data = env.unwrapped.loop.plant.model, env.unwrapped.loop.plant.data
    states = []
    for _ in range(12):
        for _ in range(4):
            env.step(action)
        state = np.empty(mujoco.mj_stateSize(model, STATE))
        mujoco.mj_getState(model, data, state, STATE)
        states.append(state)
    default = (model.opt.solver, model.opt.cone, model.opt.tolerance, model.opt.iterations)

    def qacc(solver, cone, tolerance, iterations=default[3]) -> np.ndarray:
        model.opt.solver, model.opt.cone = solver, cone
        model.opt.tolerance, model.opt.iterations = tolerance, iterations
        out = []
        for state in states:
            mujoco.mj_setState(model, data, state, STATE)
            mujoco.mj_forward(model, data)
            out.append(data.qacc.copy())
        return np.array(out)

    reference = qacc(mujoco.mjtSolver.mjSOL_NEWTON, mujoco.mjtCone.mjCONE_ELLIPTIC, 1e-15, 200)
    scale = float(np.abs(reference).max())
    errors = {name: float(np.abs(qacc(*(setting or default[:3])) - reference).max() / scale)
              for name, setting in CANDIDATES.items()}
    env.close()
    return errors


def random_actions_ms(peg: str) -> dict[str, float]:
    """CPU ms per agent step under uniform random actions (15 s episodes from seed 1, reset
    when one ends) of v0, v1 and v1 on CG at 1e-8, median of alternating 40-step windows."""
    envs = {}
    for name, version, solver in (("v0", 0, None), ("v1", 1, None),
                                  ("v1 on CG, 1e-8", 1, mujoco.mjtSolver.mjSOL_CG)):
        env = gym.make(f"pih_gym/PegInHole{peg}-v{version}", max_episode_s=15.0)
        env.reset(seed=1)
        if solver is not None:
            env.unwrapped.loop.plant.model.opt.solver = solver
        envs[name] = env
    rng = np.random.default_rng(0)
    times: dict[str, list[float]] = {name: [] for name in envs}
    for _ in range(8):
        for name, env in envs.items():
            start = time.process_time()
            for _ in range(40):
                action = rng.uniform(-1, 1, env.action_space.shape).astype(np.float32)
                _, _, terminated, truncated, _ = env.step(action)
                if terminated or truncated:
                    env.reset()
            times[name].append(1e3 * (time.process_time() - start) / 40)
    return {name: statistics.median(t) for name, t in times.items()}


def main() -> int:
    ms = closed_loop_ms()
    errors = accuracy()
    rows: dict = {name: {"agent_step_cpu_ms": ms[name], "over_v0": ms["v0"] / ms[name],
                         "qacc_error_vs_reference": errors.get(name)} for name in ms}
    rows["random_actions"] = {}
    for peg, label in (("", "20 mm"), ("30", "30 mm")):
        random_ms = random_actions_ms(peg)
        rows["random_actions"][label] = {
            name: {"agent_step_cpu_ms": value, "over_v0": random_ms["v0"] / value}
            for name, value in random_ms.items()}
    (HERE / "solver_choice.json").write_text(json.dumps(rows, indent=1) + "\n")
    print("| solver | agent step [ms] | v0 / it | qacc error vs reference |")
    print("|---|---|---|---|")
    for name, row in rows.items():
        if name == "random_actions":
            continue
        error = row["qacc_error_vs_reference"]
        print(f"| {name} | {row['agent_step_cpu_ms']:.2f} | {row['over_v0']:.2f} | "
              f"{'—' if error is None else f'{error:.1e}'} |")
    print("\n| random actions | v0 [ms] | v1 [ms] | v1 on CG [ms] | v1 / v0 | on CG / v0 |")
    print("|---|---|---|---|---|---|")
    for label, peg_rows in rows["random_actions"].items():
        v0, v1, cg = (peg_rows[k]["agent_step_cpu_ms"] for k in ("v0", "v1", "v1 on CG, 1e-8"))
        print(f"| {label} | {v0:.2f} | {v1:.2f} | {cg:.2f} | {v0 / v1:.2f} | {v0 / cg:.2f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
