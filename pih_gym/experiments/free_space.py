"""Free-space probes of the closed loop: push the tip, fit the response (tests, studies).

An external wrench pushes the tool at the tip (``Plant.apply_tip_wrench``); the controller
sees it only through the wrist sensor.
"""

from __future__ import annotations

import math

import numpy as np

from pih_gym import stiffness as st
from pih_gym.config import ControllerConfig, SceneConfig
from pih_gym.control.robot_model import rotation_error
from pih_gym.control.trajectory import PoseCommand
from pih_gym.loop import ClosedLoop

FREE_SPACE = SceneConfig(with_hole=False)


class Diverged(RuntimeError):
    """The physics diverged: :meth:`ClosedLoop.tick` returned False."""


def tick(loop: ClosedLoop, command: PoseCommand) -> None:
    """One tick; raises :class:`Diverged` if the physics diverged."""
    if not loop.tick(command):
        raise Diverged(f"physics diverged at t = {loop.time_s:.3f} s")


def large_triangular_stiffness() -> np.ndarray:
    """Paper diagonal with large upper-triangular terms (N/m, N/rad, N·m/rad)."""
    k = np.diag(st.PAPER_DIAGONAL)
    k[st.X, st.RY], k[st.Y, st.RX], k[st.X, st.Z] = -3000.0, 3000.0, 400.0
    k[st.Y, st.Z], k[st.RX, st.RZ] = -500.0, 20.0
    return k


def free_space_loop(
    stiffness: np.ndarray,
    controller: ControllerConfig | None = None,
    height_m: float = 0.05,
    settle_ticks: int = 1000,
) -> tuple[ClosedLoop, PoseCommand]:
    """A loop with the tip ``height_m`` above a flat plate, held still for ``settle_ticks``
    (tare, observer settling); returns it and the hold command."""
    loop = ClosedLoop.alone(FREE_SPACE, controller, stiffness=stiffness)
    _, rotation = loop.start_pose()
    hx, hy, hz = FREE_SPACE.nominal_hole_position_m
    robot = loop.controller.robot
    loop.reset(qpos=robot.inverse_kinematics(np.array([hx, hy, hz + height_m]), rotation,
                                             loop.plant.joint_positions()))
    command = PoseCommand(*loop.start_pose())
    for _ in range(settle_ticks):
        tick(loop, command)
    return loop, command


def push_tip(
    loop: ClosedLoop, command: PoseCommand, wrench: np.ndarray, seconds: float
) -> dict[str, np.ndarray]:
    """Push the tip with a constant world wrench; every tick records ``time_s``, the true tip
    displacement ``tip`` (n, 6) [m, rad], the admittance ``ΔX`` (n, 6) and the tracking error
    ``|tip − (X_cmd + ΔX)|`` [m] (n,)."""
    p0, r0 = loop.plant.tip_pose()
    loop.plant.apply_tip_wrench(wrench)
    ts = loop.controller_config.sampling_time_s
    tip, admittance, error = [], [], []
    for _ in range(round(seconds / ts)):
        tick(loop, command)
        p, r = loop.plant.tip_pose()
        tip.append(np.concatenate([p - p0, rotation_error(r, r0)]))
        admittance.append(loop.controller.admittance.displacement.copy())
        error.append(np.linalg.norm(p - command.position - admittance[-1][:3]))
    return {
        "time_s": np.arange(1, len(tip) + 1) * ts,
        "tip": np.array(tip),
        "admittance": np.array(admittance),
        "tracking_error_m": np.array(error),
    }


def fit_second_order(t: np.ndarray, y: np.ndarray, final: float) -> tuple[float, float]:
    """Least-squares ``(ω_n [rad/s], ζ)`` of a second-order step response scaled to ``final``:
    a grid search, then two local refinements; under-, critically and over-damped."""

    def cost(w: float, z: float) -> float:
        if z < 1.0 - 1e-9:
            wd = w * math.sqrt(1.0 - z * z)
            unit = 1.0 - np.exp(-z * w * t) * (np.cos(wd * t)
                                                + z / math.sqrt(1 - z * z) * np.sin(wd * t))
        elif z < 1.0 + 1e-9:
            unit = 1.0 - np.exp(-w * t) * (1.0 + w * t)
        else:
            s1, s2 = -w * (z - math.sqrt(z * z - 1)), -w * (z + math.sqrt(z * z - 1))
            unit = 1.0 + (s2 * np.exp(s1 * t) - s1 * np.exp(s2 * t)) / (s1 - s2)
        return float(np.sum((final * unit - y) ** 2))

    _, w0, z0 = min((cost(w, z), w, z) for w in np.linspace(2, 60, 117)
                    for z in np.linspace(0.05, 2.5, 99))
    for scale in (0.02, 0.004):
        steps = 1.0 + scale * np.arange(-10, 11)
        _, w0, z0 = min((cost(w, z), w, z) for w in w0 * steps for z in z0 * steps)
    return float(w0), float(z0)
