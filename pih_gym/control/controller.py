"""The 1 kHz admittance controller (paper Fig. blockdiagram), sim-agnostic.

One tick (:meth:`AdmittanceController.tick`), from what a real robot controller sees — joint
angles, joint velocities, the raw wrist F/T reading — to joint torques:

1. tip wrench from the sensor reading, eq. (m_peg) (:mod:`pih_gym.control.wrench`): the tool's
   modelled weight at the current orientation is subtracted, the rest tared at start;
2. admittance ``F = M ΔẌ + D ΔẊ + K ΔX``, eq. (admmitance_formula);
3. target pose ``X_cmd(t) + ΔX`` (rotation part: ``exp([Δr]×) R_cmd``);
4. inverse kinematics (Pinocchio, Newton steps warm-started from the last joint command),
   the joint command's velocity ``J⁻¹ (Ẋ_cmd + ΔẊ)`` and acceleration (its difference);
   commanded joint velocities are limited to Table I by scaling the whole step;
5. joint control: acceleration-level PD + disturbance observer, torque saturation.

The controller imports no simulator; the same class could drive a real arm.
"""

from __future__ import annotations

import numpy as np

from pih_gym.config import ControllerConfig
from pih_gym.control.admittance import Admittance
from pih_gym.control.joint_control import JointController
from pih_gym.control.robot_model import RobotModel, rotation_error, rotation_from_vector
from pih_gym.control.trajectory import PoseCommand
from pih_gym.control.wrench import SensorTare, tip_wrench, tool_gravity_reading


def _solve(jacobian: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    try:
        return np.linalg.solve(jacobian, rhs)
    except np.linalg.LinAlgError:  # singular: least squares
        return np.linalg.lstsq(jacobian, rhs, rcond=1e-9)[0]


class AdmittanceController:
    """Admittance control of the peg tip with a settable stiffness K.

    Args:
        config: controller configuration (paper Table III defaults).
        robot_mjcf: MJCF text of the robot (see ``Plant.robot_description``).
        stiffness: initial 6×6 K; default ``diag(500, 500, 500, 50, 50, 50)``.
    """

    def __init__(
        self,
        config: ControllerConfig,
        robot_mjcf: str,
        stiffness: np.ndarray | None = None,
    ) -> None:
        self.config = config
        self.ts = config.sampling_time_s
        self.robot = RobotModel(robot_mjcf)
        if stiffness is None:
            stiffness = np.diag([500.0, 500.0, 500.0, 50.0, 50.0, 50.0])
        self.admittance = Admittance(config.admittance, self.ts, stiffness)
        self.joint = JointController(config.joint, self.ts, self.robot)
        self.tare = SensorTare(config.tare_ticks)
        self.velocity_limits = np.asarray(config.joint.velocity_limits_rad_s, dtype=float)
        self.q_cmd = np.zeros(6)
        self.v_cmd = np.zeros(6)
        self.a_cmd = np.zeros(6)
        self.wrench = np.zeros(6)
        self.ik_error = np.zeros(6)

    # ------------------------------------------------------------------
    def reset(self, q: np.ndarray) -> None:
        """Start from the measured joint angles at rest; re-tare the sensor."""
        self.q_cmd = np.array(q, dtype=float)
        self.v_cmd = np.zeros(6)
        self.a_cmd = np.zeros(6)
        self.wrench = np.zeros(6)
        self.ik_error = np.zeros(6)
        self.admittance.reset()
        self.joint.reset()
        self.tare.reset()

    @property
    def stiffness(self) -> np.ndarray:
        return self.admittance.stiffness

    def set_stiffness(self, stiffness: np.ndarray) -> None:
        """Change K (takes effect at the next tick; the admittance state is kept)."""
        self.admittance.set_stiffness(stiffness)

    @property
    def tared(self) -> bool:
        """True once the wrist sensor has been tared (the command should hold still until)."""
        return self.tare.done

    def tip_pose(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The tip pose the controller's model computes from joint angles ``q``."""
        return self.robot.forward_tip_pose(q)

    # ------------------------------------------------------------------
    def tick(
        self,
        q: np.ndarray,
        v: np.ndarray,
        wrist_reading: np.ndarray,
        command: PoseCommand,
    ) -> np.ndarray:
        """One control period: measured joints + raw wrist reading + command → torques (6,)."""
        robot = self.robot
        # 1. Tip wrench (eq. m_peg) at the measured configuration.
        robot.update(q)
        sensor_p, sensor_r = robot.sensor_pose()
        tip_p, _ = robot.tip_pose()
        tool = robot.tool
        weight = tool_gravity_reading(tool.mass_kg, tool.com_in_sensor_m, sensor_r,
                                      robot.gravity_vector)
        tared = self.tare.apply(np.asarray(wrist_reading, dtype=float) - weight)
        self.wrench = tip_wrench(tared, sensor_r, tip_p - sensor_p)

        # 2. Admittance (eq. admmitance_formula), once the sensor is tared.
        if self.tare.done:
            delta = self.admittance.step(self.wrench)
        else:
            delta = self.admittance.displacement
        target_p = command.position + delta[:3]
        target_r = rotation_from_vector(delta[3:]) @ command.rotation
        target_twist = command.twist + self.admittance.velocity

        # 3. Inverse kinematics from the last joint command, rate-limited (Table I).
        step_budget = self.velocity_limits * self.ts
        q_cmd = self.q_cmd.copy()
        rhs = np.empty((6, 2))
        rhs[:, 1] = target_twist
        for _ in range(self.config.ik_iterations):
            robot.update(q_cmd)
            p, r = robot.tip_pose()
            rhs[:3, 0] = target_p - p
            rhs[3:, 0] = rotation_error(target_r, r)
            # One solve for the Newton step and the commanded joint velocity J⁻¹ (Ẋ_cmd + ΔẊ)
            # (the velocity from the last iteration's Jacobian).
            solution = _solve(robot.tip_jacobian(), rhs)
            q_cmd += solution[:, 0]
        self.ik_error = rhs[:, 0].copy()
        dq_total = q_cmd - self.q_cmd
        scale = np.min(step_budget / np.maximum(np.abs(dq_total), 1e-300))
        if scale < 1.0:
            q_cmd = self.q_cmd + dq_total * scale
        q_cmd = np.clip(q_cmd, robot.lower_limits, robot.upper_limits)

        v_cmd = solution[:, 1]
        vscale = np.min(self.velocity_limits / np.maximum(np.abs(v_cmd), 1e-300))
        if vscale < 1.0:
            v_cmd = v_cmd * vscale
        self.a_cmd = (v_cmd - self.v_cmd) / self.ts
        self.q_cmd, self.v_cmd = q_cmd, v_cmd

        # 4. Joint control.
        return self.joint.torque(q, v, self.q_cmd, self.v_cmd, self.a_cmd)
