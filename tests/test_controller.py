"""The controller in free space: the tip realises the admittance set by M, D, K.

An external wrench pushes the tool at the tip (MuJoCo ``xfrc_applied``); the controller sees it
only through the wrist sensor.
"""

from __future__ import annotations

import numpy as np
import pytest

from pih_gym import stiffness as st
from pih_gym.config import ControllerConfig
from pih_gym.control.trajectory import PoseCommand
from pih_gym.experiments.free_space import (
    fit_second_order,
    free_space_loop,
    large_triangular_stiffness,
    push_tip,
)

#: Mass of the tool beyond the wrist sensor (sensor housing, holder, 20 mm peg) [kg]: the sensor
#: measures the push minus this mass times the tip's acceleration, so the tip moves as
#: (M + m_tool) ẍ + D ẋ + K x = F in translation.
TOOL_MASS_KG = 0.40 + 2700 * np.pi * 0.01**2 * 0.06


@pytest.mark.parametrize("kind", ["diagonal", "triangular"])
def test_static_displacement_is_compliance_times_wrench(kind):
    k = np.diag(st.PAPER_DIAGONAL) if kind == "diagonal" else large_triangular_stiffness()
    wrench = np.array([2.0, -3.0, 1.5, 0.2, -0.15, 0.1])
    expected = st.compliance(k) @ wrench
    assert np.abs(expected[:3]).max() < 0.04  # stays in free space
    loop, command = free_space_loop(k)
    # 10 s: the 1.5 Hz observer takes ~8 s to work the wrist joints out of their friction.
    final = push_tip(loop, command, wrench, 10.0)["tip"][-200:].mean(axis=0)
    for block in (slice(0, 3), slice(3, 6)):
        error = np.linalg.norm(final[block] - expected[block])
        assert error <= 0.03 * np.linalg.norm(expected[block]), (final, expected)


def test_rotational_step_response_has_model_frequency_and_damping():
    """r_x mode: m = 1 kg·m², d = 5, k = 50 → ω = 7.07 rad/s, ζ = 0.354, at the real tip."""
    k = np.diag(st.PAPER_DIAGONAL)
    run = push_tip(*free_space_loop(k), np.array([0, 0, 0, 0.5, 0, 0]), 3.0)
    omega, zeta = fit_second_order(run["time_s"], run["tip"][:, 3], 0.5 / 50.0)
    assert omega == pytest.approx(np.sqrt(50.0), rel=0.10)
    assert zeta == pytest.approx(5.0 / (2 * np.sqrt(50.0)), rel=0.10)


@pytest.mark.parametrize(("kind", "axis"), [("diagonal", st.Y), ("triangular", st.Z)])
def test_translational_admittance_has_model_frequency_and_damping(kind, axis):
    """With the tool's mass beyond the sensor: (1 + m_tool) ẍ + 50 ẋ + 500 x = f.

    In the upper-triangular K the z row has no off-diagonal terms, so the z mode is this
    second-order system however large the terms that z drives in the x and y rows.
    """
    k = np.diag(st.PAPER_DIAGONAL) if kind == "diagonal" else large_triangular_stiffness()
    wrench = np.zeros(6)
    wrench[axis] = 5.0
    run = push_tip(*free_space_loop(k), wrench, 2.0)
    final = (st.compliance(k) @ wrench)[axis]
    omega, zeta = fit_second_order(run["time_s"], run["admittance"][:, axis], final)
    mass = 1.0 + TOOL_MASS_KG
    assert omega == pytest.approx(np.sqrt(500.0 / mass), rel=0.10)
    assert zeta == pytest.approx(50.0 / (2 * np.sqrt(500.0 * mass)), rel=0.10)


@pytest.mark.xfail(strict=True, reason=(
    "The paper's joint PD (Kp = 600, Kd = 50: poles at -20 and -30 rad/s) is not faster than "
    "the translational admittance mode (18.6 rad/s with the tool mass), so the real tip lags "
    "the admittance command: fitted ω ≈ 15 rad/s, ζ ≈ 0.73 vs 18.6, 0.93 predicted. "
    "Acceleration feed-forward would close the gap but chatters in contact (see docs)."))
def test_translational_step_response_at_the_real_tip():
    run = push_tip(*free_space_loop(np.diag(st.PAPER_DIAGONAL)), np.array([0, 5.0, 0, 0, 0, 0]),
                   2.0)
    omega, zeta = fit_second_order(run["time_s"], run["tip"][:, 1], 0.01)
    mass = 1.0 + TOOL_MASS_KG
    assert omega == pytest.approx(np.sqrt(500.0 / mass), rel=0.10)
    assert zeta == pytest.approx(50.0 / (2 * np.sqrt(500.0 * mass)), rel=0.10)


def test_position_loop_tracks_under_15_newton_load():
    """Steady state: the real tip is within 0.1 mm of X_cmd + ΔX with 15 N on it."""
    loop, command = free_space_loop(np.diag([5000.0, 5000.0, 5000.0, 50.0, 50.0, 50.0]))
    push_tip(loop, command, np.array([0.0, 0.0, 15.0, 0.0, 0.0, 0.0]), 2.0)
    target = command.position + loop.controller.admittance.displacement[:3]
    tip, _ = loop.plant.tip_pose()
    assert np.linalg.norm(tip - target) < 1e-4
    assert loop.controller.admittance.displacement[2] == pytest.approx(15.0 / 5000.0, rel=0.03)


def test_joint_velocity_limits_are_enforced():
    """A 10 cm jump of the command: commanded and measured joint speeds stay at Table I."""
    loop, command = free_space_loop(np.diag(st.PAPER_DIAGONAL), height_m=0.08)
    limits = np.asarray(ControllerConfig().joint.velocity_limits_rad_s)
    far = PoseCommand(command.position + np.array([-0.10, 0.10, 0.0]), command.rotation)
    peak_cmd = np.zeros(6)
    peak = np.zeros(6)
    q_cmd = loop.controller.q_cmd.copy()
    for _ in range(1500):
        assert loop.tick(far)
        rate = np.abs(loop.controller.q_cmd - q_cmd) / 0.001
        q_cmd = loop.controller.q_cmd.copy()
        peak_cmd = np.maximum(peak_cmd, rate)
        peak = np.maximum(peak, np.abs(loop.plant.joint_velocities()))
    assert np.all(peak_cmd <= limits + 1e-9)
    assert np.any(peak_cmd > 0.99 * limits)  # the limit was actually reached
    assert np.all(peak <= 1.05 * limits), (peak, limits)
    tip, _ = loop.plant.tip_pose()
    assert np.linalg.norm(tip - far.position) < 1e-3  # and it still gets there


def test_torques_saturate_at_table_one():
    loop, _ = free_space_loop(np.diag(st.PAPER_DIAGONAL))
    limits = np.asarray(ControllerConfig().joint.torque_limits_nm)
    q = loop.plant.joint_positions()
    tau = loop.controller.joint.torque(q, np.zeros(6), q + 1.0, np.zeros(6), np.zeros(6))
    np.testing.assert_allclose(np.abs(tau), limits)
    assert loop.controller.joint.saturated.all()
