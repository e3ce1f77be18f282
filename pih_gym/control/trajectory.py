"""Command trajectories of the tip (the paper's "simple trajectory": no search motion)."""

from __future__ import annotations

from dataclasses import dataclass, field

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
