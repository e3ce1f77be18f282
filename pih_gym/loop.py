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
        admittance_controller: AdmittanceController | None = None,
    ) -> None:
        """``admittance_controller``: use this controller (e.g. a row of a batched one, or the
        previous plant's when only the plate changes) instead of building one; it must have
        been built for the same robot and ``controller`` config."""
        self.controller_config = controller or ControllerConfig()
        self.plant = Plant(scene, sensor, self.controller_config.sampling_time_s, seed)
        if admittance_controller is None:
            admittance_controller = AdmittanceController(
                self.controller_config, Plant.robot_description(self.plant.scene), stiffness)
        elif stiffness is not None:
            admittance_controller.set_stiffness(stiffness)
        self.controller = admittance_controller
        # The robot interface of one tick, read into these buffers (no allocation per tick).
        self._q = np.zeros(6)
        self._v = np.zeros(6)
        self._reading = np.zeros(6)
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
        plant.read_robot_interface(self._q, self._v, self._reading)
        tau = self.controller.tick(self._q, self._v, self._reading, command)
        self.ticks += 1
        return plant.step(tau)
