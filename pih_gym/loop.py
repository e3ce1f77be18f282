"""A plant and a controller ticked together at the control period: the closed loop.

The loop passes only the robot interface — joint angles, joint velocities, the raw wrist
reading, joint torques — between :class:`~pih_gym.sim.plant.Plant` and
:class:`~pih_gym.control.controller.AdmittanceController`. The env and the experiments build on
it.
"""

from __future__ import annotations

import numpy as np

from pih_gym.config import ControllerConfig, SceneConfig, SensorConfig
from pih_gym.control.controller import AdmittanceController
from pih_gym.control.trajectory import PoseCommand
from pih_gym.sim.plant import Plant


class ClosedLoop:
    """Plant + admittance controller. ``tick`` advances both by one control period."""

    def __init__(
        self,
        scene: SceneConfig | None = None,
        controller: ControllerConfig | None = None,
        sensor: SensorConfig | None = None,
        stiffness: np.ndarray | None = None,
        seed: int | None = None,
    ) -> None:
        self.controller_config = controller or ControllerConfig()
        self.plant = Plant(scene, sensor, self.controller_config.sampling_time_s, seed)
        self.controller = AdmittanceController(
            self.controller_config, Plant.robot_description(self.plant.scene), stiffness
        )
        self.ticks = 0
        self.reset()

    @property
    def scene(self) -> SceneConfig:
        return self.plant.scene

    @property
    def time_s(self) -> float:
        """Controller time since reset [s] (ticks × Ts)."""
        return self.ticks * self.controller_config.sampling_time_s

    def reset(self, qpos: np.ndarray | None = None, seed: int | None = None) -> None:
        self.plant.reset(qpos, seed)
        self.controller.reset(self.plant.joint_positions())
        self.ticks = 0

    def start_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Tip pose the controller believes it is at (its model at the measured joints)."""
        return self.controller.tip_pose(self.plant.joint_positions())

    def tick(self, command: PoseCommand) -> bool:
        """One control period; returns False once the physics has diverged."""
        plant = self.plant
        tau = self.controller.tick(
            plant.joint_positions(), plant.joint_velocities(), plant.wrist_reading(), command
        )
        self.ticks += 1
        return plant.step(tau)
