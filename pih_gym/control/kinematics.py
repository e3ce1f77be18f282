"""Serial-chain kinematics of the arm for many configurations at once (compiled with numba).

The controller's hot path needs, per tick and per env, the tip and sensor poses, the tip
Jacobian and the gravity torques. Pinocchio computes them for one ``q`` per call and costs a
few µs of Python binding per call; :func:`chain_kinematics` computes the same quantities in
compiled code from the joint placements Pinocchio parsed from the MJCF (:class:`SerialChain`),
so Pinocchio stays the one reading of the robot description and this module only evaluates it.
``tests/test_kinematics.py`` checks every output against Pinocchio to 1e-12.

Conventions (as in :mod:`pih_gym.control.robot_model`): joint ``j``'s frame is
``T_j = T_{j−1} · P_j · Rot(a_j, q_j)`` with ``P_j`` its placement in the parent joint frame and
``a_j`` its unit axis (joint frame); frames ``tip`` and ``ft_sensor`` hang on the last joint.
The tip Jacobian is ``LOCAL_WORLD_ALIGNED``: column ``j`` is ``[ω_j × (p_tip − o_j); ω_j]`` with
``ω_j = R_j a_j`` (world axes). Gravity torques ``g(q) = −Σ_{k ≥ j} m_k (ω_j × (c_k − o_j)) · g``
(``c_k`` the centre of mass of link ``k``, world): the torques that hold the arm still.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np
import pinocchio as pin

NJ = 6


@dataclass(frozen=True)
class SerialChain:
    """A 6-revolute-joint serial arm as arrays, read from a Pinocchio model.

    All arrays float64; shapes in the comments. ``frame_rotation``/``frame_translation`` hold
    the tip (index 0) and the sensor (index 1) placements in the last joint's frame.
    """

    placement_rotation: np.ndarray  # (6, 3, 3) P_j rotation, parent joint frame
    placement_translation: np.ndarray  # (6, 3) P_j translation [m]
    axis: np.ndarray  # (6, 3) unit joint axis, joint frame
    frame_rotation: np.ndarray  # (2, 3, 3) tip, sensor in joint 6's frame
    frame_translation: np.ndarray  # (2, 3) [m]
    link_mass: np.ndarray  # (6,) [kg], bodies fixed to joint j merged (Pinocchio's inertias)
    link_com: np.ndarray  # (6, 3) centre of mass, joint frame [m]
    gravity: np.ndarray  # (3,) [m/s²], world

    @classmethod
    def from_pinocchio(cls, model: pin.Model, tip_frame: int, sensor_frame: int) -> SerialChain:
        """Read the chain; raises ``ValueError`` if the model is not 6 revolute joints in
        series with both frames on the last one."""
        if model.njoints != NJ + 1:
            raise ValueError(f"expected 6 joints, the model has {model.njoints - 1}")
        rot = np.empty((NJ, 3, 3))
        trans = np.empty((NJ, 3))
        axis = np.empty((NJ, 3))
        mass = np.empty(NJ)
        com = np.empty((NJ, 3))
        unit = {"JointModelRX": (1.0, 0.0, 0.0), "JointModelRY": (0.0, 1.0, 0.0),
                "JointModelRZ": (0.0, 0.0, 1.0)}
        for j in range(1, NJ + 1):
            joint = model.joints[j]
            if model.parents[j] != j - 1:
                raise ValueError(f"joint {j} is not in series (parent {model.parents[j]})")
            name = joint.shortname()
            if name in unit:
                axis[j - 1] = unit[name]
            elif name == "JointModelRevoluteUnaligned":
                axis[j - 1] = np.asarray(joint.extract().axis, dtype=float)
            else:
                raise ValueError(f"joint {j} is {name}, expected a revolute joint")
            rot[j - 1] = model.jointPlacements[j].rotation
            trans[j - 1] = model.jointPlacements[j].translation
            mass[j - 1] = model.inertias[j].mass
            com[j - 1] = model.inertias[j].lever
        frame_rot = np.empty((2, 3, 3))
        frame_trans = np.empty((2, 3))
        for i, frame_id in enumerate((tip_frame, sensor_frame)):
            frame = model.frames[frame_id]
            if frame.parentJoint != NJ:
                raise ValueError(f"frame {frame.name!r} is not on the last joint")
            frame_rot[i] = frame.placement.rotation
            frame_trans[i] = frame.placement.translation
        return cls(rot, trans, axis, frame_rot, frame_trans, mass, com,
                   np.array(model.gravity.linear, dtype=float))

    def arrays(self) -> tuple[np.ndarray, ...]:
        """The arrays in :func:`chain_kinematics`'s argument order."""
        return (self.placement_rotation, self.placement_translation, self.axis,
                self.frame_rotation, self.frame_translation, self.link_mass, self.link_com,
                self.gravity)


@numba.njit(cache=True)
def joint_frames(chain_rot, chain_trans, axis, q, joint_rot, joint_pos):
    """World rotation ``R_j`` (6, 3, 3) and origin ``o_j`` (6, 3) of every joint frame at one
    ``q`` (6,), written into ``joint_rot`` and ``joint_pos``."""
    rot_prev = np.eye(3)
    pos_prev = np.zeros(3)
    local = np.empty((3, 3))
    for j in range(NJ):
        # Rodrigues: Rot(a, θ) = c I + s [a]× + (1 − c) a aᵀ.
        c, s = np.cos(q[j]), np.sin(q[j])
        ax, ay, az = axis[j, 0], axis[j, 1], axis[j, 2]
        t = 1.0 - c
        local[0, 0] = c + t * ax * ax
        local[0, 1] = t * ax * ay - s * az
        local[0, 2] = t * ax * az + s * ay
        local[1, 0] = t * ay * ax + s * az
        local[1, 1] = c + t * ay * ay
        local[1, 2] = t * ay * az - s * ax
        local[2, 0] = t * az * ax - s * ay
        local[2, 1] = t * az * ay + s * ax
        local[2, 2] = c + t * az * az
        for r in range(3):
            joint_pos[j, r] = pos_prev[r] + (rot_prev[r, 0] * chain_trans[j, 0]
                                             + rot_prev[r, 1] * chain_trans[j, 1]
                                             + rot_prev[r, 2] * chain_trans[j, 2])
        # R_j = R_{j−1} P_j Rot(a_j, q_j)
        for r in range(3):
            for k in range(3):
                acc = 0.0
                for m in range(3):
                    rp = (rot_prev[r, 0] * chain_rot[j, 0, m] + rot_prev[r, 1] * chain_rot[j, 1, m]
                          + rot_prev[r, 2] * chain_rot[j, 2, m])
                    acc += rp * local[m, k]
                joint_rot[j, r, k] = acc
        rot_prev = joint_rot[j]
        pos_prev = joint_pos[j]


@numba.njit(cache=True)
def frame_pose(joint_rot, joint_pos, frame_rot, frame_trans, index, out_pos, out_rot):
    """Pose of frame ``index`` (0 tip, 1 sensor) in the world from the last joint's frame."""
    last_rot = joint_rot[NJ - 1]
    for r in range(3):
        out_pos[r] = joint_pos[NJ - 1, r]
        for m in range(3):
            out_pos[r] += last_rot[r, m] * frame_trans[index, m]
        for k in range(3):
            acc = 0.0
            for m in range(3):
                acc += last_rot[r, m] * frame_rot[index, m, k]
            out_rot[r, k] = acc


@numba.njit(cache=True)
def point_jacobian(joint_rot, joint_pos, axis, point, out_jac):
    """``LOCAL_WORLD_ALIGNED`` Jacobian (6, 6) of a point fixed to the last link."""
    for j in range(NJ):
        for r in range(3):  # ω_j = R_j a_j
            out_jac[3 + r, j] = (joint_rot[j, r, 0] * axis[j, 0]
                                 + joint_rot[j, r, 1] * axis[j, 1]
                                 + joint_rot[j, r, 2] * axis[j, 2])
        wx, wy, wz = out_jac[3, j], out_jac[4, j], out_jac[5, j]
        dx = point[0] - joint_pos[j, 0]
        dy = point[1] - joint_pos[j, 1]
        dz = point[2] - joint_pos[j, 2]
        out_jac[0, j] = wy * dz - wz * dy
        out_jac[1, j] = wz * dx - wx * dz
        out_jac[2, j] = wx * dy - wy * dx


@numba.njit(cache=True)
def gravity_torques(joint_rot, joint_pos, axis, link_mass, link_com, gravity, out_tau):
    """``g(q)`` (6,) [N·m] from the joint frames: ``−Σ_{k≥j} m_k (ω_j × (c_k − o_j)) · g``."""
    com = np.empty((NJ, 3))
    for k in range(NJ):
        for r in range(3):
            com[k, r] = joint_pos[k, r] + (joint_rot[k, r, 0] * link_com[k, 0]
                                           + joint_rot[k, r, 1] * link_com[k, 1]
                                           + joint_rot[k, r, 2] * link_com[k, 2])
    for j in range(NJ):
        wx = (joint_rot[j, 0, 0] * axis[j, 0] + joint_rot[j, 0, 1] * axis[j, 1]
              + joint_rot[j, 0, 2] * axis[j, 2])
        wy = (joint_rot[j, 1, 0] * axis[j, 0] + joint_rot[j, 1, 1] * axis[j, 1]
              + joint_rot[j, 1, 2] * axis[j, 2])
        wz = (joint_rot[j, 2, 0] * axis[j, 0] + joint_rot[j, 2, 1] * axis[j, 1]
              + joint_rot[j, 2, 2] * axis[j, 2])
        tau = 0.0
        for k in range(j, NJ):
            dx = com[k, 0] - joint_pos[j, 0]
            dy = com[k, 1] - joint_pos[j, 1]
            dz = com[k, 2] - joint_pos[j, 2]
            # (ω × d) · (m g)
            tau += link_mass[k] * ((wy * dz - wz * dy) * gravity[0]
                                   + (wz * dx - wx * dz) * gravity[1]
                                   + (wx * dy - wy * dx) * gravity[2])
        out_tau[j] = -tau


@numba.njit(cache=True)
def chain_kinematics(chain_rot, chain_trans, axis, frame_rot, frame_trans, link_mass, link_com,
                     gravity, q, tip_pos, tip_rot, sensor_pos, sensor_rot, tip_jac, grav):
    """For each row of ``q`` (n, 6): tip pose (n, 3), (n, 3, 3), sensor pose, tip Jacobian
    (n, 6, 6) and gravity torques (n, 6), written into the output arrays."""
    joint_rot = np.empty((NJ, 3, 3))
    joint_pos = np.empty((NJ, 3))
    for i in range(q.shape[0]):
        joint_frames(chain_rot, chain_trans, axis, q[i], joint_rot, joint_pos)
        frame_pose(joint_rot, joint_pos, frame_rot, frame_trans, 0, tip_pos[i], tip_rot[i])
        frame_pose(joint_rot, joint_pos, frame_rot, frame_trans, 1, sensor_pos[i], sensor_rot[i])
        point_jacobian(joint_rot, joint_pos, axis, tip_pos[i], tip_jac[i])
        gravity_torques(joint_rot, joint_pos, axis, link_mass, link_com, gravity, grav[i])
