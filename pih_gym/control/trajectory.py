"""Command trajectories of the tip (the paper's "simple trajectory": no search motion).

:class:`VerticalApproach` is one env's command (readable, any time ``t``);
:func:`vertical_approach_commands` evaluates the same command for every env of a batch at its
own controller time, in one compiled call (the batched loop's per-tick command).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numba
import numpy as np


@dataclass(frozen=True)
class PoseCommand:
    """Commanded tip pose ``X_cmd`` and its twist, world frame."""

    position: np.ndarray
    """Tip position (3,) [m]."""
    rotation: np.ndarray
    """Tip orientation (3, 3)."""
    twist: np.ndarray = field(default_factory=lambda: np.zeros(6))
    """``[v (m/s), ω (rad/s)]`` (6,), world axes."""


@dataclass(frozen=True)
class VerticalApproach:
    """Hold, then move the tip straight down at constant speed to ``command_depth_m`` below
    the (believed) surface, then hold: the paper's vertical command (Sec. III-B, ΔL = 20 mm).

    ``z(t) = max(z_start − speed · (t − hold), surface_z − depth)`` for ``t ≥ hold``.
    """

    start_position: np.ndarray
    rotation: np.ndarray
    surface_z_m: float
    command_depth_m: float = 0.020
    speed_m_s: float = 0.010
    hold_s: float = 0.2

    def __post_init__(self) -> None:
        if not self.speed_m_s > 0.0:
            raise ValueError(f"speed_m_s must be > 0, got {self.speed_m_s}")
        if not self.command_depth_m >= 0.0:
            raise ValueError(f"command_depth_m must be >= 0, got {self.command_depth_m}")
        if not self.hold_s >= 0.0:
            raise ValueError(f"hold_s must be >= 0, got {self.hold_s}")

    @property
    def final_z_m(self) -> float:
        return self.surface_z_m - self.command_depth_m

    @property
    def arrival_time_s(self) -> float:
        """Time at which the command reaches its final depth [s]."""
        return self.hold_s + max(0.0, self.start_position[2] - self.final_z_m) / self.speed_m_s

    def __call__(self, t: float) -> PoseCommand:
        p = np.array(self.start_position, dtype=float)
        twist = np.zeros(6)
        if t > self.hold_s:
            z = p[2] - self.speed_m_s * (t - self.hold_s)
            if z > self.final_z_m:
                twist[2] = -self.speed_m_s
            p[2] = max(z, self.final_z_m)
        return PoseCommand(position=p, rotation=self.rotation, twist=twist)


@numba.njit(cache=True)
def vertical_approach_commands(active, ticks, ts, start_s, start_z, final_z, speed, hold,
                               cmd_pos, cmd_twist):
    """:class:`VerticalApproach` of every env ``i`` with ``active[i]`` at its time
    ``t = ticks[i]·ts − start_s[i]`` (controller ticks since reset × Ts, minus the
    approach's start time): ``z = max(z0 − speed (t − hold), z_final)`` after ``hold``,
    twist ``−speed`` while moving, into ``cmd_pos[i, 2]`` and ``cmd_twist[i, 2]`` (the other
    entries are the caller's: the start x, y and zeros). The parameters are the
    approach's fields, one array entry per env (``start_z`` = ``start_position[2]``,
    ``final_z`` = :attr:`VerticalApproach.final_z_m`, ``speed`` = ``speed_m_s``, ``hold`` =
    ``hold_s``); the float operations are the class's, so the same bits."""
    for i in range(ticks.shape[0]):
        if not active[i]:
            continue
        t = ticks[i] * ts - start_s[i]
        cmd_twist[i, 2] = 0.0
        cmd_pos[i, 2] = start_z[i]
        if t > hold[i]:
            z = start_z[i] - speed[i] * (t - hold[i])
            if z > final_z[i]:
                cmd_twist[i, 2] = -speed[i]
            cmd_pos[i, 2] = max(z, final_z[i])
