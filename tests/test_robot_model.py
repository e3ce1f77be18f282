"""The arm model: Table I values in the MJCF, and Pinocchio agreeing with MuJoCo."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from pih_gym.config import PAPER_LINK_LENGTHS_M, PAPER_TORQUE_LIMITS_NM, SceneConfig
from pih_gym.control.robot_model import RobotModel
from pih_gym.resources import asset_path
from pih_gym.sim.plant import Plant


def test_asset_found_and_compiles_without_warnings():
    model = mujoco.MjModel.from_xml_path(str(asset_path("arm.xml")))
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    for _ in range(100):
        data.ctrl[:] = data.qfrc_bias[:6]
        mujoco.mj_step(model, data)
    assert all(w.number == 0 for w in data.warning)
    with pytest.raises(FileNotFoundError, match=r"nope\.xml"):
        asset_path("nope.xml")


def test_arm_carries_table_one():
    model = mujoco.MjModel.from_xml_path(str(asset_path("arm.xml")))
    assert model.nq == 6 and model.nu == 6
    np.testing.assert_allclose(model.actuator_ctrlrange[:, 1], PAPER_TORQUE_LIMITS_NM)
    np.testing.assert_allclose(model.actuator_ctrlrange[:, 0], -np.array(PAPER_TORQUE_LIMITS_NM))
    # Link length from the previous joint: distance between consecutive joint origins (the
    # first from the base), and link 6 from joint 5 to the flange joint.
    lengths = [np.linalg.norm(model.body(f"link{i}").pos) for i in range(1, 7)]
    np.testing.assert_allclose(lengths, PAPER_LINK_LENGTHS_M)
    assert model.sensor("ft_force").type == mujoco.mjtSensor.mjSENS_FORCE
    assert model.sensor("ft_torque").type == mujoco.mjtSensor.mjSENS_TORQUE


def test_home_keyframe_holds_peg_vertical_above_hole():
    plant = Plant(SceneConfig())
    tip, rot = plant.tip_pose()
    np.testing.assert_allclose(rot[:, 2], [0.0, 0.0, -1.0], atol=1e-5)  # peg axis down
    hole, _ = plant.hole_pose()
    np.testing.assert_allclose(tip[:2], hole[:2], atol=1e-5)
    assert 0.005 < tip[2] - hole[2] < 0.02


@pytest.mark.parametrize("peg_diameter_m", [0.020, 0.030])
def test_pinocchio_matches_mujoco_at_random_configurations(peg_diameter_m):
    clearance = 40e-6 if peg_diameter_m == 0.020 else 420e-6
    plant = Plant(SceneConfig(peg_diameter_m=peg_diameter_m, clearance_m=clearance))
    robot = RobotModel(Plant.robot_description(plant.scene))
    model, data = plant.model, plant.data
    tip = model.site("tip").id
    rng = np.random.default_rng(7)
    for _ in range(20):
        q = rng.uniform(robot.lower_limits, robot.upper_limits)
        data.qpos[:] = q
        data.qvel[:] = 0.0
        mujoco.mj_forward(model, data)
        robot.update(q)
        position, rotation = robot.tip_pose()
        np.testing.assert_allclose(position, data.site_xpos[tip], atol=1e-9)
        np.testing.assert_allclose(rotation, data.site_xmat[tip].reshape(3, 3), atol=1e-9)
        jacp, jacr = np.zeros((3, 6)), np.zeros((3, 6))
        mujoco.mj_jacSite(model, data, jacp, jacr, tip)
        np.testing.assert_allclose(robot.tip_jacobian(), np.vstack([jacp, jacr]), atol=1e-9)
        mass = np.zeros((6, 6))
        mujoco.mj_fullM(model, data, mass)
        np.testing.assert_allclose(robot.mass_matrix(q), mass, atol=1e-9)
        np.testing.assert_allclose(robot.gravity(q), data.qfrc_bias, atol=1e-9)


def test_jacobian_matches_finite_differences():
    robot = RobotModel(Plant.robot_description(SceneConfig()))
    rng = np.random.default_rng(3)
    q = rng.uniform(robot.lower_limits, robot.upper_limits) * 0.5
    robot.update(q)
    jac = robot.tip_jacobian()
    p0, r0 = robot.tip_pose()
    eps = 1e-7
    for j in range(6):
        dq = np.zeros(6)
        dq[j] = eps
        p1, r1 = robot.forward_tip_pose(q + dq)
        np.testing.assert_allclose((p1 - p0) / eps, jac[:3, j], atol=1e-6)
        from pih_gym.control.robot_model import rotation_error

        np.testing.assert_allclose(rotation_error(r1, r0) / eps, jac[3:, j], atol=1e-6)
