"""The discrete admittance model, eq. (admmitance_formula), and the tip-wrench transform."""

from __future__ import annotations

import numpy as np
import pytest

from pih_gym import stiffness as st
from pih_gym.config import AdmittanceConfig
from pih_gym.control.admittance import Admittance
from pih_gym.control.wrench import SensorTare, tip_wrench

TS = 0.001


def test_random_triangular_stiffness_is_stable_in_the_discrete_update():
    rng = np.random.default_rng(11)
    config = AdmittanceConfig()
    for i in range(1000):
        diagonal = rng.uniform(1.0, 1000.0, 6)
        k = st.triangular_stiffness(rng.uniform(-1e4, 1e4, 15), diagonal, upper=bool(i % 2))
        np.testing.assert_array_equal(st.stiffness_eigenvalues(k), diagonal)
        adm = Admittance(config, TS, k)
        radius = np.max(np.abs(np.linalg.eigvals(adm.update_matrix())))
        assert radius < 1.0, f"unstable update (spectral radius {radius}) for diagonal {diagonal}"


def test_eigenvalues_of_update_are_the_per_axis_modes():
    """Block-triangular: the update's eigenvalues are those of each axis m s² + d s + k alone."""
    k = st.triangular_stiffness(np.full(15, 5e3), [300.0, 500.0, 700.0, 30.0, 50.0, 70.0])
    config = AdmittanceConfig()
    full = np.sort_complex(np.linalg.eigvals(Admittance(config, TS, k).update_matrix()))
    diag_only = np.sort_complex(
        np.linalg.eigvals(Admittance(config, TS, np.diag(np.diag(k))).update_matrix())
    )
    np.testing.assert_allclose(full, diag_only, atol=1e-6)


def test_static_limit_is_compliance_times_wrench():
    k = st.analytic_design_for_peg(0.005, 0.010, 0.01002, 0.02)
    adm = Admittance(AdmittanceConfig(), TS, k)
    wrench = np.array([1.0, -2.0, 15.0, 0.05, -0.08, 0.0])
    for _ in range(20000):
        adm.step(wrench)
    np.testing.assert_allclose(adm.displacement, st.compliance(k) @ wrench, rtol=1e-6,
                               atol=1e-12)


def test_step_response_has_the_model_frequency_and_damping():
    """Rotation about x: m = 1, d = 5, k = 50 → ω = 7.07 rad/s, ζ = 0.354; first overshoot."""
    adm = Admittance(AdmittanceConfig(), TS, np.diag(st.PAPER_DIAGONAL))
    wrench = np.zeros(6)
    wrench[3] = 1.0
    trace = np.array([adm.step(wrench)[3] for _ in range(3000)])
    zeta, omega = 5.0 / (2.0 * np.sqrt(50.0)), np.sqrt(50.0)
    overshoot = np.exp(-zeta * np.pi / np.sqrt(1 - zeta**2))
    peak_time = np.pi / (omega * np.sqrt(1 - zeta**2))
    assert trace.max() / (1.0 / 50.0) - 1.0 == pytest.approx(overshoot, rel=0.02)
    assert (np.argmax(trace) + 1) * TS == pytest.approx(peak_time, rel=0.02)


def test_bad_stiffness_is_refused():
    adm = Admittance(AdmittanceConfig(), TS, np.eye(6))
    with pytest.raises(ValueError, match="6x6"):
        adm.set_stiffness(np.eye(5))
    bad = np.eye(6)
    bad[0, 1] = np.nan
    with pytest.raises(ValueError, match="finite"):
        adm.set_stiffness(bad)


def test_tip_wrench_moves_the_moment_to_the_tip():
    """A force f applied at the tip reads τ = l_e × f at the sensor; the tip moment is zero."""
    rng = np.random.default_rng(2)
    for _ in range(10):
        rotation = np.linalg.qr(rng.normal(size=(3, 3)))[0]
        rotation *= np.sign(np.linalg.det(rotation))
        lever = rng.normal(size=3) * 0.1
        force_world = rng.normal(size=3) * 10
        moment_world = rng.normal(size=3)
        sensor_moment_world = moment_world + np.cross(lever, force_world)
        reading = np.concatenate([rotation.T @ force_world, rotation.T @ sensor_moment_world])
        np.testing.assert_allclose(tip_wrench(reading, rotation, lever),
                                   np.concatenate([force_world, moment_world]), atol=1e-12)


def test_tare_removes_the_average_offset():
    tare = SensorTare(4)
    offset = np.array([0.0, 0.0, 4.4, 0.01, 0.0, 0.0])
    for _ in range(4):
        np.testing.assert_array_equal(tare.apply(offset + 0.001), np.zeros(6))
    assert tare.done
    np.testing.assert_allclose(tare.apply(offset + np.arange(6)), np.arange(6) - 0.001)


def test_cross3_equals_numpy_cross():
    from pih_gym.control.wrench import cross3

    rng = np.random.default_rng(5)
    for _ in range(100):
        a, b = rng.normal(size=3), rng.normal(size=3)
        np.testing.assert_allclose(cross3(a, b), np.cross(a, b), atol=1e-15)
