"""Speed benchmark: the control tick against bare MuJoCo physics (issue "Benchmark and speed").

``pih-gym bench [--out FILE.json]`` (or ``python -m pih_gym.bench``) measures, in one process
and on the default env's scene and settings:

* ``bare_physics_us_per_tick`` — ``mj_step`` alone for one control tick's sub-steps, with the
  peg pressed on the plate (``plate``) and inside the hole (``hole``): the physical limit;
* ``tick_us`` — one full 1 kHz tick (sensors → controller → torques → physics), same states;
* ``ratio`` — ``tick_us / bare_physics_us_per_tick``;
* ``controller_breakdown_us`` — the controller's stages timed alone on a recorded state;
* ``agent_steps_per_s`` and ``real_time_factor`` — ``env.step`` with the analytic policy;
* ``batched`` — per-env tick cost of N = 1, 4, 16 envs stepped in lock-step
  (``gymnasium.vector.SyncVectorEnv``: no batched controller yet), and the throughput of
  ``AsyncVectorEnv`` with 2 workers against 1.

Every figure is the median of repeated runs; the spread (max/min of the repeats) is reported,
so noisy numbers are visible. Compare ratios measured in one run, not absolute times.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from pih_gym import stiffness as st
from pih_gym.config import SceneConfig
from pih_gym.control.robot_model import rotation_error, rotation_from_vector
from pih_gym.control.trajectory import PoseCommand, VerticalApproach
from pih_gym.control.wrench import tip_wrench, tool_gravity_reading
from pih_gym.envs.config import PegInHoleConfig
from pih_gym.loop import ClosedLoop


def _repeat(fn: Callable[[], float], repeats: int) -> dict[str, float]:
    """Median and spread (max/min) of ``repeats`` calls of ``fn`` (each returns µs)."""
    values = [fn() for _ in range(repeats)]
    return {"median": statistics.median(values), "spread": max(values) / min(values)}


def _pressed_loop(hole_offset_m: tuple[float, float]) -> tuple[ClosedLoop, PoseCommand]:
    """The default env's scene and controller, the peg pressed down (on the plate, or in the
    hole when the offset is 0) with the paper's analytic K."""
    config = PegInHoleConfig()
    scene = dataclasses.replace(config.scene, hole_offset_m=hole_offset_m)
    k = st.analytic_design_for_peg(0.005, scene.peg_radius_m, scene.hole_radius_m, 0.02)
    loop = ClosedLoop(scene, config.controller, config.sensor, stiffness=k)
    start, rotation = loop.start_pose()
    approach = VerticalApproach(start, rotation, scene.nominal_hole_position_m[2],
                                config.command_depth_m, 0.010)
    for _ in range(round((approach.arrival_time_s + 0.3) / 0.001)):
        loop.tick(approach(loop.time_s))
    return loop, approach(1e3)


def _time_ticks(step: Callable[[], Any], ticks: int) -> float:
    start = time.perf_counter()
    for _ in range(ticks):
        step()
    return (time.perf_counter() - start) / ticks * 1e6


def _measure_case(
    hole_offset_m: tuple[float, float], ticks: int, repeats: int
) -> tuple[dict[str, float], dict[str, float]]:
    """(bare physics, full tick) timings from one pressed state, restored before each run."""
    import mujoco

    loop, command = _pressed_loop(hole_offset_m)
    plant = loop.plant
    model, data = plant.model, plant.data
    snapshot = (data.qpos.copy(), data.qvel.copy(), data.act.copy(), data.time)

    def restore() -> None:
        data.qpos[:], data.qvel[:], data.act[:] = snapshot[:3]
        data.time = snapshot[3]
        mujoco.mj_forward(model, data)

    def physics_only() -> float:
        restore()
        n = plant.substeps
        return _time_ticks(lambda: [mujoco.mj_step(model, data) for _ in range(n)], ticks)

    def full_tick() -> float:
        restore()
        return _time_ticks(lambda: loop.tick(command), ticks)

    return _repeat(physics_only, repeats), _repeat(full_tick, repeats)


def measure_ticks(ticks: int = 400, repeats: int = 7) -> dict[str, Any]:
    """Bare physics vs full tick, peg on the plate (5 mm off) and in the hole (aligned)."""
    bare, full = {}, {}
    for case, offset in (("plate", (0.005, 0.0)), ("hole", (0.0, 0.0))):
        bare[case], full[case] = _measure_case(offset, ticks, repeats)
    return {
        "bare_physics_us_per_tick": {c: v["median"] for c, v in bare.items()},
        "tick_us": {c: v["median"] for c, v in full.items()},
        "ratio": {c: full[c]["median"] / bare[c]["median"] for c in bare},
        "spread": {f"bare_{c}": bare[c]["spread"] for c in bare}
        | {f"tick_{c}": full[c]["spread"] for c in full},
    }


def measure_breakdown(repeats: int = 7, calls: int = 2000) -> dict[str, float]:
    """Each controller stage alone, on the state of a pressed peg [µs per call]."""
    loop, command = _pressed_loop((0.005, 0.0))
    controller = loop.controller
    robot = controller.robot
    q = loop.plant.joint_positions()
    v = loop.plant.joint_velocities()
    reading = loop.plant.wrist_reading()
    tool = robot.tool
    robot.update(q)
    sensor_p, sensor_r = robot.sensor_pose()
    tip_p, _ = robot.tip_pose()
    wrench = controller.wrench.copy()
    delta = controller.admittance.displacement.copy()
    q_cmd = controller.q_cmd.copy()

    def kinematics() -> None:
        robot.update(q)
        robot.sensor_pose()
        robot.tip_pose()

    def wrench_transform() -> None:
        weight = tool_gravity_reading(tool.mass_kg, tool.com_in_sensor_m, sensor_r,
                                      robot.gravity_vector)
        tip_wrench(reading - weight, sensor_r, tip_p - sensor_p)

    def admittance() -> None:
        controller.admittance.step(wrench)

    def inverse_kinematics() -> None:
        robot.update(q_cmd)
        p, r = robot.tip_pose()
        jac = robot.tip_jacobian()
        target_r = rotation_from_vector(delta[3:]) @ command.rotation
        error = np.concatenate([command.position + delta[:3] - p, rotation_error(target_r, r)])
        np.linalg.solve(jac, error)
        np.linalg.solve(jac, command.twist)

    def joint_control() -> None:
        controller.joint.torque(q, v, q_cmd, np.zeros(6), np.zeros(6))

    stages = {"kinematics": kinematics, "wrench_transform": wrench_transform,
              "admittance": admittance, "inverse_kinematics": inverse_kinematics,
              "joint_control": joint_control}
    return {name: _repeat(lambda fn=fn: _time_ticks(fn, calls), repeats)["median"]
            for name, fn in stages.items()}


def measure_env(steps: int = 100, repeats: int = 3) -> dict[str, float]:
    """``env.step`` with the analytic policy: agent steps per second and real-time factor."""
    import gymnasium as gym

    import pih_gym  # noqa: F401  (registers the ids)
    from pih_gym.policies import load_policy

    env = gym.make("pih_gym/PegInHole-v0")
    policy = load_policy("analytic", env)

    def run() -> float:
        obs, _ = env.reset(seed=0, options={"hole_offset": (0.005, 0.0)})
        start = time.perf_counter()
        for _ in range(steps):
            action, _ = policy.predict(obs)
            obs, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                obs, _ = env.reset(seed=1, options={"hole_offset": (0.005, 0.0)})
        return (time.perf_counter() - start) / steps * 1e6

    result = _repeat(run, repeats)
    dt = env.unwrapped.dt
    env.close()
    step_s = result["median"] * 1e-6
    return {"agent_steps_per_s": 1.0 / step_s, "real_time_factor": dt / step_s,
            "agent_step_spread": result["spread"]}


def _make_env() -> Any:
    import gymnasium as gym

    import pih_gym  # noqa: F401

    return gym.make("pih_gym/PegInHole-v0")


def measure_batched(sizes: tuple[int, ...] = (1, 4, 16), steps: int = 20) -> dict[str, Any]:
    """Lock-step vector envs: per-env tick cost, and AsyncVectorEnv on 2 workers vs 1."""
    import gymnasium as gym

    ticks_per_step = PegInHoleConfig().control_steps_per_action
    out: dict[str, Any] = {}
    for n in sizes:
        envs = gym.vector.SyncVectorEnv([_make_env] * n)
        envs.reset(seed=0)
        actions = np.zeros((n, 15), np.float32)
        start = time.perf_counter()
        for _ in range(steps):
            envs.step(actions)
        elapsed = time.perf_counter() - start
        envs.close()
        out[str(n)] = {"per_env_tick_us": elapsed / (steps * n * ticks_per_step) * 1e6,
                       "env_ticks_per_s": steps * n * ticks_per_step / elapsed}
    throughput = {}
    for workers in (1, 2):
        envs = gym.vector.AsyncVectorEnv([_make_env] * workers, context="spawn")
        envs.reset(seed=0)
        actions = np.zeros((workers, 15), np.float32)
        start = time.perf_counter()
        for _ in range(steps):
            envs.step(actions)
        throughput[workers] = steps * workers * ticks_per_step / (time.perf_counter() - start)
        envs.close()
    out["async_env_ticks_per_s"] = {str(w): t for w, t in throughput.items()}
    out["async_speedup_2_vs_1"] = throughput[2] / throughput[1]
    return out


def run_benchmark(quick: bool = False) -> dict[str, Any]:
    """All figures; ``quick`` shortens every measurement (for tests)."""
    ticks = measure_ticks(ticks=50 if quick else 400, repeats=3 if quick else 7)
    breakdown = measure_breakdown(repeats=3 if quick else 7, calls=200 if quick else 2000)
    env = measure_env(steps=20 if quick else 100, repeats=1 if quick else 3)
    batched = measure_batched(sizes=(1, 4) if quick else (1, 4, 16), steps=3 if quick else 20)
    return {**ticks, "controller_breakdown_us": breakdown, **env, "batched": batched,
            "scene": repr(SceneConfig())}


def format_table(result: dict[str, Any]) -> str:
    lines = ["| figure | plate | hole |", "|---|---|---|"]
    for key in ("bare_physics_us_per_tick", "tick_us", "ratio"):
        lines.append(f"| {key} | {result[key]['plate']:.1f} | {result[key]['hole']:.1f} |")
    lines.append("")
    lines.append("| controller stage | µs |")
    lines.append("|---|---|")
    for stage, us in result["controller_breakdown_us"].items():
        lines.append(f"| {stage} | {us:.1f} |")
    lines.append("")
    lines.append(f"agent_steps_per_s {result['agent_steps_per_s']:.1f}, real_time_factor "
                 f"{result['real_time_factor']:.2f}")
    for n, figures in result["batched"].items():
        if isinstance(figures, dict) and "per_env_tick_us" in figures:
            lines.append(f"batched N={n}: {figures['per_env_tick_us']:.1f} µs per env tick")
    lines.append(f"AsyncVectorEnv 2 workers vs 1: "
                 f"{result['batched']['async_speedup_2_vs_1']:.2f}x")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="pih-gym bench", description=__doc__.split("\n")[0])
    parser.add_argument("--out", default=None, help="write the figures as JSON")
    parser.add_argument("--quick", action="store_true", help="short measurements (noisy)")
    args = parser.parse_args(argv)
    result = run_benchmark(quick=args.quick)
    print(format_table(result))
    if args.out:
        Path(args.out).write_text(json.dumps(result, indent=1, default=float))
        print(f"wrote {args.out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
