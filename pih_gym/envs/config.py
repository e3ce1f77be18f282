"""Configuration of the PegInHole environment (frozen dataclasses, validated on construction)."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

from pih_gym.config import ControllerConfig, SceneConfig, SensorConfig, substeps_per_tick
from pih_gym.envs.actions import ActionScaling


def _check(name: str, value: float, *, positive: bool = False, nonneg: bool = False) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    if positive and value <= 0:
        raise ValueError(f"{name} must be > 0, got {value!r}")
    if nonneg and value < 0:
        raise ValueError(f"{name} must be >= 0, got {value!r}")


@dataclass(frozen=True)
class RewardConfig:
    """Weights of the reward terms; each term is also returned as ``info["reward_<term>"]``.

    ``progress`` and ``success`` use the true hole position (privileged); ``force`` and
    ``time`` use only what the robot measures.
    """

    progress: float = 100.0
    """Per metre of decrease of the distance-to-goal ``lateral error + max(0, d* − depth)``."""
    success: float = 10.0
    """Once, when the insertion depth reaches the success depth."""
    force: float = 0.01
    """Per newton by which the peak tip force of the step exceeds ``force_threshold_n``."""
    force_threshold_n: float = 30.0
    time: float = 0.01
    """Per agent step (a constant cost of time)."""
    failure: float = 10.0
    """Once, when the episode ends in failure (force limit, divergence, tip lost). Without it
    ending an episode early is a way out of the time and force costs: PPO trained without it
    learned to fail within ~1.6 s (training/README.md)."""

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            _check(f.name, getattr(self, f.name), nonneg=True)


@dataclass(frozen=True)
class RandomizationConfig:
    """Per-episode randomisation, drawn from the env's seeded RNG (all off by default but the
    hole position error, which is the paper's task)."""

    hole_offset_half_range_m: float = 0.005
    """Hole position error uniform in ±this square in x and y [m] (paper: ±5 mm)."""
    friction_range: tuple[float, float] | None = None
    """μ uniform in this range; None: the scene's friction."""
    clearance_range_m: tuple[float, float] | None = None
    """Diametral clearance uniform in this range (a part tolerance) [m]; None: the scene's. The
    plant is rebuilt for each new clearance (~25 ms)."""
    hole_tilt_std_rad: float = 0.0
    """Standard deviation of the hole tilt about x and y [rad]."""
    force_noise_std_n: float | None = None
    """Overrides the sensor's force noise; torque noise is this × 0.02 m."""
    bias_std_n: float = 0.0
    """Per-episode sensor force bias, normal with this std [N] (torque bias × 0.02 m)."""

    def __post_init__(self) -> None:
        _check("hole_offset_half_range_m", self.hole_offset_half_range_m, nonneg=True)
        _check("hole_tilt_std_rad", self.hole_tilt_std_rad, nonneg=True)
        _check("bias_std_n", self.bias_std_n, nonneg=True)
        if self.force_noise_std_n is not None:
            _check("force_noise_std_n", self.force_noise_std_n, nonneg=True)
        if self.clearance_range_m is not None:
            low, high = self.clearance_range_m
            _check("clearance_range_m[0]", low, nonneg=True)
            _check("clearance_range_m[1]", high, nonneg=True)
            if low > high:
                raise ValueError(f"clearance_range_m must be (low, high), got "
                                 f"{self.clearance_range_m}")
        if self.friction_range is not None:
            low, high = self.friction_range
            _check("friction_range[0]", low, nonneg=True)
            _check("friction_range[1]", high, nonneg=True)
            if low > high:
                raise ValueError(f"friction_range must be (low, high), got {self.friction_range}")


@dataclass(frozen=True)
class PegInHoleConfig:
    """Everything a PegInHole episode depends on. Defaults: the paper's 20 mm peg, 40 µm
    clearance, ±5 mm position error, diagonal [500 500 500 50 50 50], ΔL = 20 mm."""

    scene: SceneConfig = field(default_factory=lambda: SceneConfig(friction=0.1))
    """Physical scene; friction 0.1 by default (the paper gives no value for its experiment;
    its design assumes μ = 0 and its simulation used 0.4)."""
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    sensor: SensorConfig = field(
        default_factory=lambda: SensorConfig(force_noise_std_n=0.05, torque_noise_std_nm=0.002)
    )
    """Wrist sensor: white noise of 0.05 N and 0.002 N·m per channel (a small 6-axis sensor's
    resolution), so repeated trials at one location differ, as on a real robot."""
    action: ActionScaling = field(default_factory=ActionScaling)
    reward: RewardConfig = field(default_factory=RewardConfig)
    randomization: RandomizationConfig = field(default_factory=RandomizationConfig)
    control_steps_per_action: int = 50
    """Controller ticks per agent step: 50 × 1 ms → the agent acts at 20 Hz."""
    max_episode_s: float = 15.0
    """Time limit of an episode [s] (truncation). The command reaches ΔL after 4.4 s; the
    paper's insertions took tens of seconds on the real robot."""
    command_depth_m: float = 0.020
    """ΔL: the vertical command goes this far below the (nominal) plate surface [m]."""
    start_height_m: float = 0.002
    """Tip height above the surface at reset [m]."""
    approach_speed_m_s: float = 0.005
    """Speed of the vertical command [m/s]. At 10 mm/s the first impact (~100 N for a few ms)
    kicks the 1 kg admittance mass off the plate; 5 mm/s lands within ~15 N."""
    success_depth_m: float = 0.010
    """Insertion depth (tip below the true hole's surface, inside the hole) counted a success."""
    max_force_n: float = 100.0
    """Safety limit [N]: the episode fails when the measured tip force, averaged over one agent
    step, exceeds it (impacts of a few ms are reported in ``info["max_force_n"]``)."""
    lost_distance_m: float = 0.025
    """Failure when the tip is this far laterally from the true hole axis [m]."""
    hunting_force_error_n: float = 5.0
    """Force error assumed for the hunting width in ``info`` (paper Sec. II-E) [N]."""
    observe_velocity: bool = False
    """Append the tip twist (6) to the observation."""
    observe_stiffness: bool = False
    """Append the current K (21 upper-triangular entries, scaled) to the observation."""

    def __post_init__(self) -> None:
        if not isinstance(self.control_steps_per_action, int) or self.control_steps_per_action < 1:
            raise ValueError(f"control_steps_per_action must be an integer >= 1, got "
                             f"{self.control_steps_per_action!r}")
        substeps_per_tick(self.scene.timestep_s, self.controller.sampling_time_s)
        for name in ("max_episode_s", "command_depth_m", "start_height_m", "approach_speed_m_s",
                     "success_depth_m", "max_force_n", "lost_distance_m"):
            _check(name, getattr(self, name), positive=True)
        _check("hunting_force_error_n", self.hunting_force_error_n, nonneg=True)
        if self.success_depth_m >= self.scene.hole_depth_m:
            raise ValueError(f"success_depth_m={self.success_depth_m} must be smaller than "
                             f"hole_depth_m={self.scene.hole_depth_m}")
        for name in ("observe_velocity", "observe_stiffness"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"{name} must be True or False, got {getattr(self, name)!r}")
        if self.max_episode_steps < 1:
            raise ValueError(f"max_episode_s={self.max_episode_s} is shorter than one agent step")

    @property
    def agent_period_s(self) -> float:
        """Agent step ``dt`` [s] = ticks per action × Ts."""
        return self.control_steps_per_action * self.controller.sampling_time_s

    @property
    def max_episode_steps(self) -> int:
        return int(self.max_episode_s / self.agent_period_s + 1e-9)

    @classmethod
    def from_kwargs(cls, **kwargs: Any) -> PegInHoleConfig:
        """Build a config from flat keyword overrides, e.g. ``peg_diameter_m=0.03``,
        ``friction=0.2``, ``action_mode="paper"``, ``control_steps_per_action=25``.

        Top-level fields are matched first, then fields of the nested configs (``scene``,
        ``controller``, ``sensor``, ``action`` — ``action_mode`` for its ``mode`` —,
        ``reward`` — as ``reward_<field>`` —, ``randomization``). An unknown name raises
        ``ValueError`` listing it."""
        base = cls()
        top = {f.name for f in dataclasses.fields(cls)}
        nested: dict[str, dict[str, Any]] = {n: {} for n in ("scene", "controller", "sensor",
                                                               "action", "reward",
                                                               "randomization")}
        direct: dict[str, Any] = {}
        unknown = []
        for key, value in kwargs.items():
            if key in top:
                direct[key] = value
            elif key == "action_mode":
                nested["action"]["mode"] = value
            elif key.startswith("reward_") and key[7:] in _names(RewardConfig):
                nested["reward"][key[7:]] = value
            else:
                owner = next((n for n in ("scene", "sensor", "action", "randomization",
                                          "controller") if key in _names(type(getattr(base, n)))),
                             None)
                if owner is None:
                    unknown.append(key)
                else:
                    nested[owner][key] = value
        if unknown:
            raise ValueError(f"unknown PegInHole option(s): {', '.join(sorted(unknown))}")
        for name, values in nested.items():
            if values:
                current = direct.get(name, getattr(base, name))
                direct[name] = dataclasses.replace(current, **values)
        return dataclasses.replace(base, **direct)


def _names(cls: type) -> set[str]:
    return {f.name for f in dataclasses.fields(cls)}
