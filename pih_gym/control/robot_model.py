"""The controller's kinematic and dynamic model of the arm (Pinocchio).

Built from the same MJCF text the simulator compiles (:meth:`pih_gym.sim.plant.Plant.
robot_description`), so there is one description of the robot. Frames: ``tip`` (centre of the
peg's bottom face) and ``ft_sensor`` (the wrist sensor). Jacobians are ``LOCAL_WORLD_ALIGNED``:
``[v; ω]`` of the frame origin in world axes, shape (6, nv).

Calling convention (as in pink): :meth:`RobotModel.update` runs forward kinematics, joint
Jacobians and frame placements for one ``q``; the ``*_pose`` / ``*_jacobian`` accessors read
what the last ``update`` computed.
"""

from __future__ import annotations

import os
import tempfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

TIP_FRAME = "tip"
SENSOR_FRAME = "ft_sensor"


@dataclass(frozen=True)
class ToolLoad:
    """What hangs on the wrist sensor: mass [kg] and centre of mass in the sensor frame [m]."""

    mass_kg: float
    com_in_sensor_m: np.ndarray


def tool_load_from_mjcf(mjcf_xml: str, body: str = "tool", site: str = SENSOR_FRAME) -> ToolLoad:
    """Read the tool's mass and centre of mass (relative to the sensor site) from the MJCF.

    The sensor site must be on the tool body, unrotated. Raises ``ValueError`` naming what is
    missing.
    """
    root = ET.fromstring(mjcf_xml)
    node = next((b for b in root.iter("body") if b.get("name") == body), None)
    if node is None:
        raise ValueError(f"the robot MJCF has no body named {body!r}")
    inertial = node.find("inertial")
    sensor = next((s for s in node.findall("site") if s.get("name") == site), None)
    if inertial is None or sensor is None:
        raise ValueError(f"body {body!r} needs an <inertial> and the site {site!r}")
    com = np.array([float(v) for v in inertial.get("pos", "0 0 0").split()])
    site_pos = np.array([float(v) for v in sensor.get("pos", "0 0 0").split()])
    return ToolLoad(float(inertial.get("mass")), com - site_pos)


class RobotModel:
    """Pinocchio ``Model``/``Data`` of the arm, with the peg tip and wrist sensor frames."""

    def __init__(self, mjcf_xml: str) -> None:
        fd, path = tempfile.mkstemp(suffix=".xml")
        try:
            with os.fdopen(fd, "w") as f:
                f.write(mjcf_xml)
            self.model = pin.buildModelFromMJCF(path)
        finally:
            os.unlink(path)
        if self.model.nq != 6 or self.model.nv != 6:
            raise ValueError(f"expected a 6-joint arm, the MJCF has nq={self.model.nq}")
        self.data = self.model.createData()
        for name in (TIP_FRAME, SENSOR_FRAME):
            if not self.model.existFrame(name):
                raise ValueError(f"the robot MJCF has no site/frame named {name!r}")
        self.tip_id = self.model.getFrameId(TIP_FRAME)
        self.sensor_id = self.model.getFrameId(SENSOR_FRAME)
        self.tool = tool_load_from_mjcf(mjcf_xml)
        self.gravity_vector = np.array(self.model.gravity.linear)
        self.lower_limits = self.model.lowerPositionLimit.copy()
        self.upper_limits = self.model.upperPositionLimit.copy()

    def update(self, q: np.ndarray) -> None:
        """Forward kinematics, joint Jacobians and frame placements at ``q``."""
        pin.computeJointJacobians(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)

    def tip_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Tip position (3,) [m] and rotation (3, 3), world frame, from the last update."""
        placement = self.data.oMf[self.tip_id]
        return placement.translation.copy(), placement.rotation.copy()

    def sensor_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Sensor position (3,) [m] and rotation (3, 3), world frame, from the last update."""
        placement = self.data.oMf[self.sensor_id]
        return placement.translation.copy(), placement.rotation.copy()

    def tip_jacobian(self) -> np.ndarray:
        """Tip Jacobian (6, 6) ``[v; ω]`` in world axes, from the last update."""
        return pin.getFrameJacobian(
            self.model, self.data, self.tip_id, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        )

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """Gravity torques g(q) [N·m], shape (6,)."""
        return pin.computeGeneralizedGravity(self.model, self.data, q).copy()

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """Joint-space mass matrix M(q) [kg·m²], shape (6, 6), including armature."""
        m = pin.crba(self.model, self.data, q)
        return np.triu(m) + np.triu(m, 1).T

    def inverse_dynamics(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        """``M(q) a + C(q, v) v + g(q)`` [N·m] (recursive Newton–Euler)."""
        return pin.rnea(self.model, self.data, q, v, a).copy()

    def inverse_kinematics(
        self,
        position: np.ndarray,
        rotation: np.ndarray,
        q_start: np.ndarray,
        iterations: int = 50,
        tolerance: float = 1e-12,
    ) -> np.ndarray:
        """Joint angles that put the tip at ``(position, rotation)`` (Newton from ``q_start``).

        Raises ``ValueError`` if the pose is not reached (out of reach or singular).
        """
        q = np.array(q_start, dtype=float)
        for _ in range(iterations):
            self.update(q)
            p, r = self.tip_pose()
            error = np.concatenate([position - p, rotation_error(rotation, r)])
            if np.linalg.norm(error) < tolerance:
                return q
            q = q + np.linalg.lstsq(self.tip_jacobian(), error, rcond=1e-9)[0]
        raise ValueError(f"inverse kinematics did not reach the tip pose at {position!r}")

    def forward_tip_pose(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Tip pose at ``q`` (runs forward kinematics)."""
        pin.framesForwardKinematics(self.model, self.data, q)
        return self.tip_pose()


def rotation_error(target: np.ndarray, current: np.ndarray) -> np.ndarray:
    """Rotation vector (3,) [rad], world axes, that turns ``current`` into ``target``:
    ``log(R_target R_currentᵀ)``."""
    return pin.log3(target @ current.T)


def rotation_from_vector(rotvec: np.ndarray) -> np.ndarray:
    """Rotation matrix ``exp([r]×)`` of a rotation vector [rad]."""
    return pin.exp3(np.asarray(rotvec, dtype=float))
