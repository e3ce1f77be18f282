"""The compiled control tick against its readable references: serial-chain kinematics vs
Pinocchio, rotation exp/log vs Pinocchio, the 6×6 solve vs numpy, and a whole tick vs the
numpy/Pinocchio implementation of the same stages."""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin
import pytest

from pih_gym import stiffness as st
from pih_gym.config import ControllerConfig, SceneConfig
from pih_gym.control.controller import AdmittanceController, BatchedAdmittanceController
from pih_gym.control.fixed_size import rotation_error, rotation_exp, solve
from pih_gym.control.kinematics import SerialChain, chain_kinematics
from pih_gym.control.robot_model import RobotModel
from pih_gym.control.robot_model import rotation_error as reference_rotation_error
from pih_gym.control.trajectory import PoseCommand, VerticalApproach
from pih_gym.control.wrench import tip_wrench, tool_gravity_reading
from pih_gym.loop import ClosedLoop
from pih_gym.sim.plant import Plant


@pytest.mark.parametrize("peg_diameter_m", [0.020, 0.030])
def test_chain_kinematics_equals_pinocchio(peg_diameter_m):
    robot = RobotModel(Plant.robot_description(SceneConfig(peg_diameter_m=peg_diameter_m,
                                                           clearance_m=420e-6)))
    chain = SerialChain.from_pinocchio(robot.model, robot.tip_id, robot.sensor_id)
    rng = np.random.default_rng(4)
    n = 64
    q = rng.uniform(robot.lower_limits, robot.upper_limits, (n, 6))
    out = (np.empty((n, 3)), np.empty((n, 3, 3)), np.empty((n, 3)), np.empty((n, 3, 3)),
           np.empty((n, 6, 6)), np.empty((n, 6)))
    chain_kinematics(*chain.arrays(), q, *out)
    tip_p, tip_r, sensor_p, sensor_r, jac, gravity = out
    for i in range(n):
        robot.update(q[i])
        p, r = robot.tip_pose()
        sp, sr = robot.sensor_pose()
        np.testing.assert_allclose(tip_p[i], p, rtol=0, atol=1e-12)
        np.testing.assert_allclose(tip_r[i], r, rtol=0, atol=1e-12)
        np.testing.assert_allclose(sensor_p[i], sp, rtol=0, atol=1e-12)
        np.testing.assert_allclose(sensor_r[i], sr, rtol=0, atol=1e-12)
        np.testing.assert_allclose(jac[i], robot.tip_jacobian(), rtol=0, atol=1e-12)
        np.testing.assert_allclose(gravity[i], robot.gravity(q[i]), rtol=0, atol=1e-12)


def test_chain_refuses_a_non_serial_or_non_revolute_model():
    model = pin.buildSampleModelHumanoidRandom()
    with pytest.raises(ValueError, match="joints"):
        SerialChain.from_pinocchio(model, 0, 0)


def test_rotation_exp_and_log_equal_pinocchio():
    rng = np.random.default_rng(8)
    directions = rng.normal(size=(20, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    vectors = [d * angle for angle in (1e-9, 1e-6, 1e-3, 0.3, 1.5, 3.0) for d in directions]
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    vectors += [axis * (np.pi - eps) for eps in (1e-2, 1e-5, 1e-9)]
    out_r = np.empty((3, 3))
    out_w = np.empty(3)
    for w in vectors:
        rotation_exp(w, out_r)
        np.testing.assert_allclose(out_r, pin.exp3(w), rtol=0, atol=1e-14)
        target = pin.exp3(rng.normal(size=3))
        current = pin.exp3(w).T @ target  # target · currentᵀ = exp(w)
        rotation_error(target, current, out_w)
        np.testing.assert_allclose(out_w, reference_rotation_error(target, current), rtol=0,
                                   atol=2e-7 if np.linalg.norm(w) > 3.0 else 1e-12)
        np.testing.assert_allclose(out_w, w, rtol=0,
                                   atol=2e-7 if np.linalg.norm(w) > 3.0 else 1e-12)


def test_solve_equals_numpy_and_falls_back_to_least_squares():
    rng = np.random.default_rng(9)
    out = np.empty((6, 2))
    for _ in range(50):
        a = rng.normal(size=(6, 6))
        b = rng.normal(size=(6, 2))
        assert solve(a, b, out)
        np.testing.assert_allclose(out, np.linalg.solve(a, b), rtol=1e-10, atol=1e-12)
    a[:, 3] = a[:, 2]  # exactly singular
    assert not solve(a, b, out)
    np.testing.assert_allclose(out, np.linalg.lstsq(a, b, rcond=1e-9)[0], atol=1e-5)


def _reference_tick(controller: AdmittanceController, q, v, reading, command: PoseCommand):
    """The tick written with the readable numpy/Pinocchio stages (the pre-compiled code)."""
    robot = controller.robot
    robot.update(q)
    sensor_p, sensor_r = robot.sensor_pose()
    tip_p, _ = robot.tip_pose()
    weight = tool_gravity_reading(robot.tool.mass_kg, robot.tool.com_in_sensor_m, sensor_r,
                                  robot.gravity_vector)
    tared = controller.tare.apply(reading - weight)
    controller.wrench[:] = tip_wrench(tared, sensor_r, tip_p - sensor_p)
    adm = controller.admittance
    delta = adm.step(controller.wrench) if controller.tare.done else adm.displacement
    target_p = command.position + delta[:3]
    target_r = pin.exp3(delta[3:]) @ command.rotation
    q_cmd = controller.q_cmd.copy()
    rhs = np.empty((6, 2))
    rhs[:, 1] = command.twist + adm.velocity
    for _ in range(controller.config.ik_iterations):
        robot.update(q_cmd)
        p, r = robot.tip_pose()
        rhs[:3, 0] = target_p - p
        rhs[3:, 0] = reference_rotation_error(target_r, r)
        solution = np.linalg.solve(robot.tip_jacobian(), rhs)
        q_cmd += solution[:, 0]
    limits = controller.velocity_limits
    dq = q_cmd - controller.q_cmd
    scale = np.min(limits * controller.ts / np.maximum(np.abs(dq), 1e-300))
    if scale < 1.0:
        q_cmd = controller.q_cmd + dq * scale
    q_cmd = np.clip(q_cmd, robot.lower_limits, robot.upper_limits)
    v_cmd = solution[:, 1]
    vscale = np.min(limits / np.maximum(np.abs(v_cmd), 1e-300))
    if vscale < 1.0:
        v_cmd = v_cmd * vscale
    controller.a_cmd[:] = (v_cmd - controller.v_cmd) / controller.ts
    controller.q_cmd[:], controller.v_cmd[:] = q_cmd, v_cmd
    return controller.joint.torque(q, v, q_cmd, v_cmd, controller.a_cmd)


def _state(controller: AdmittanceController) -> np.ndarray:
    adm, joint = controller.admittance, controller.joint
    return np.concatenate([controller.q_cmd, controller.v_cmd, controller.a_cmd,
                           controller.wrench, adm.displacement, adm.velocity,
                           adm.acceleration, joint.disturbance])


@pytest.mark.parametrize("ik_iterations", [1, 3])
def test_compiled_tick_equals_the_readable_stages(ik_iterations):
    """From the same states (free motion, taring, the peg pressed on the plate), the compiled
    tick and the numpy/Pinocchio stages agree to 1e-9 in every output (rounding only)."""
    config = dataclasses.replace(ControllerConfig(), ik_iterations=ik_iterations)
    scene = SceneConfig(hole_offset_m=(0.004, 0.002))
    k = st.analytic_design_for_peg(0.005, scene.peg_radius_m, scene.hole_radius_m, 0.02)
    loop = ClosedLoop.alone(scene, config, stiffness=k, seed=1)
    start, rotation = loop.start_pose()
    approach = VerticalApproach(start, rotation, scene.nominal_hole_position_m[2], 0.02)
    reference = AdmittanceController.alone(config, Plant.robot_description(scene), k)
    checked = 0
    for tick in range(1600):
        command = approach(loop.time_s)
        if tick in (5, 99, 100, 101, 700, 1599):  # taring, tare done, moving, in contact
            q = loop.plant.joint_positions()
            v = loop.plant.joint_velocities()
            reading = loop.plant.wrist_reading()
            for dst, src in ((reference.state, loop.controller.state),
                             (reference.admittance.state, loop.controller.admittance.state),
                             (reference.joint.state, loop.controller.joint.state),
                             (reference.tare.state, loop.controller.tare.state)):
                for field in dataclasses.fields(src):
                    getattr(dst, field.name)[...] = getattr(src, field.name)
            expected = _reference_tick(reference, q, v, reading, command)
            tau = loop.controller.tick(q, v, reading, command).copy()
            np.testing.assert_allclose(tau, expected, rtol=0, atol=1e-9)
            np.testing.assert_allclose(_state(loop.controller), _state(reference), rtol=1e-9,
                                       atol=1e-9)
            assert loop.plant.step(tau)
            loop.ticks += 1
            checked += 1
        else:
            assert loop.tick(command)
    assert checked == 6
    assert loop.controller.tare.done


def test_rows_of_a_batch_compute_what_a_lone_controller_does():
    """Row i of a batch ticked with the others equals a controller of its own, bit for bit."""
    mjcf = Plant.robot_description(SceneConfig())
    config = ControllerConfig()
    batch = BatchedAdmittanceController(3, config, mjcf)
    lone = [AdmittanceController.alone(config, mjcf) for _ in range(3)]
    rng = np.random.default_rng(2)
    robot = batch.robot
    q0 = rng.uniform(-0.5, 0.5, (3, 6)) + np.array([0.0, 0.7, 1.7, 0.0, 0.7, 0.0])
    for i in range(3):
        batch.controllers[i].reset(q0[i])
        lone[i].reset(q0[i])
    p, r = robot.forward_tip_pose(q0[0])
    cmd_p, cmd_r = np.tile(p, (3, 1)), np.tile(r, (3, 1, 1))
    cmd_tw = np.zeros((3, 6))
    for _ in range(150):
        q = q0 + rng.normal(0, 1e-3, (3, 6))
        v = rng.normal(0, 1e-2, (3, 6))
        reading = rng.normal(0, 1.0, (3, 6))
        active = rng.random(3) < 0.8
        tau = batch.tick(q, v, reading, cmd_p, cmd_r, cmd_tw, active).copy()
        for i in np.flatnonzero(active):
            expected = lone[i].tick(q[i], v[i], reading[i],
                                    PoseCommand(cmd_p[i], cmd_r[i], cmd_tw[i]))
            np.testing.assert_array_equal(tau[i], expected)
            np.testing.assert_array_equal(_state(batch.controllers[i]), _state(lone[i]))
