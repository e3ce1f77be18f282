"""Tests for pih_gym.stiffness (pure numpy; numbers, not smoke)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from pih_gym import stiffness as st
from pih_gym.stiffness import RX, RY, RZ, X, Y, Z

MM = 1e-3
PAPER_M = np.ones(6)
PAPER_D = np.array([50.0, 50.0, 50.0, 5.0, 5.0, 5.0])
PEGS = [(10.0 * MM, 10.02 * MM), (15.0 * MM, 15.21 * MM)]  # (r, R): 20 mm and 30 mm pegs


# ----------------------------------------------------------------------------- helpers
def _column_centroid_distance(d: float, r: float, R: float, n: int = 200_000) -> float:
    """Independent fine-grid estimate of l: midpoint quadrature over x-columns of the peg disk
    minus the hole disk centred at (d, 0); returns -x_centroid."""
    x = -r + (np.arange(n) + 0.5) * (2.0 * r / n)
    h_peg = np.sqrt(r * r - x * x)
    h_hole = np.sqrt(np.clip(R * R - (x - d) ** 2, 0.0, None))
    length = 2.0 * (h_peg - np.minimum(h_peg, h_hole))
    return float(-(x * length).sum() / length.sum())


def _grid_centroid(r: float, R: float, hole_xy: np.ndarray, n: int = 801) -> np.ndarray:
    """2-D midpoint-grid centroid of the face part resting on the plate (hole at hole_xy)."""
    g = -r + (np.arange(n) + 0.5) * (2.0 * r / n)
    gx, gy = np.meshgrid(g, g, indexing="ij")
    rest = (gx**2 + gy**2 <= r * r) & ((gx - hole_xy[0]) ** 2 + (gy - hole_xy[1]) ** 2 > R * R)
    return np.array([gx[rest].mean(), gy[rest].mean()])


def _face_wrench(p_cop: np.ndarray, fz: float) -> np.ndarray:
    """Wrench on the peg about the tip from a plate force (0, 0, fz) at p_cop: tau = p x f."""
    return np.array([0.0, 0.0, fz, p_cop[1] * fz, -p_cop[0] * fz, 0.0])


def _match_max_rel_error(a: np.ndarray, b: np.ndarray) -> float:
    """Greedy nearest-neighbour matching of two multisets of complex numbers."""
    rest = list(np.ravel(b))
    worst = 0.0
    for z in a:
        k = int(np.argmin(np.abs(np.array(rest) - z)))
        worst = max(worst, abs(rest.pop(k) - z) / max(abs(z), 1e-300))
    return worst


def _random_triangular(rng: np.random.Generator, upper: bool) -> np.ndarray:
    return st.triangular_stiffness(
        rng.uniform(-1e4, 1e4, 15), rng.uniform(1.0, 1000.0, 6), upper=upper
    )


# ----------------------------------------------------------------------------- structure
def test_constants_and_indices() -> None:
    assert st.AXES == ("x", "y", "z", "rx", "ry", "rz")
    assert (X, Y, Z, RX, RY, RZ) == (0, 1, 2, 3, 4, 5)
    np.testing.assert_array_equal(st.PAPER_DIAGONAL, [500, 500, 500, 50, 50, 50])
    assert not st.PAPER_DIAGONAL.flags.writeable
    up, lo = st.off_diagonal_indices(True), st.off_diagonal_indices(False)
    np.testing.assert_array_equal(np.stack(up), np.stack(np.triu_indices(6, 1)))
    assert list(zip(*lo, strict=True))[:4] == [(1, 0), (2, 0), (2, 1), (3, 0)]
    for rows, cols in (up, lo):
        assert len(rows) == 15
        flat = rows * 6 + cols
        assert np.all(np.diff(flat) > 0)  # row-major order
    assert np.all(up[0] < up[1]) and np.all(lo[0] > lo[1])


def test_triangular_stiffness_layout_and_floor() -> None:
    off = np.arange(1.0, 16.0)
    K = st.triangular_stiffness(off, [500, -3, 0, 50, 1e-9, 50], diagonal_floor=1e-3)
    assert K.dtype == np.float64 and K.shape == (6, 6)
    np.testing.assert_array_equal(np.diag(K), [500, 1e-3, 1e-3, 50, 1e-3, 50])
    np.testing.assert_array_equal(K[np.triu_indices(6, 1)], off)
    assert np.all(np.tril(K, -1) == 0.0) and st.is_triangular(K)
    L = st.triangular_stiffness(off, upper=False)
    np.testing.assert_array_equal(L[np.tril_indices(6, -1)], off)
    assert L[2, 1] == 3.0 and np.all(np.triu(L, 1) == 0.0)
    assert not np.shares_memory(st.triangular_stiffness(np.zeros(15)), st.PAPER_DIAGONAL)
    full = st.PAPER_DIAGONAL + np.ones((6, 6))
    assert not st.is_triangular(full)
    assert st.is_triangular(K + 1e-10 * np.tril(np.ones((6, 6)), -1), atol=1e-9)


def test_random_triangular_eigen_poles_and_compliance() -> None:
    rng = np.random.default_rng(20260101)
    worst_poles = 0.0
    n_ill = 0
    for i in range(1000):
        upper = i % 2 == 0
        K = _random_triangular(rng, upper)
        diag = np.diag(K)
        ev = st.stiffness_eigenvalues(K)
        assert ev.dtype == np.float64
        np.testing.assert_array_equal(ev, diag)
        # LAPACK's balancing (gebal) permutes a triangular matrix into isolated 1x1 blocks, so
        # eigvals stays accurate even with off-diagonals 1e4 times the diagonal.
        lam = np.linalg.eigvals(K)
        np.testing.assert_allclose(np.sort(lam.real), np.sort(diag), rtol=1e-6)
        assert np.max(np.abs(lam.imag)) <= 1e-6 * diag.max()
        poles = st.admittance_poles(PAPER_M, PAPER_D, K)
        assert poles.shape == (12,) and np.all(poles.real < 0.0)
        worst_poles = max(
            worst_poles, _match_max_rel_error(poles, st.block_triangular_modes(PAPER_M, PAPER_D, K))
        )
        if np.linalg.cond(K) > 1e12:  # a few random draws (~0.1 %) are ill-conditioned
            n_ill += 1
            with pytest.raises(ValueError, match="ill-conditioned"):
                st.compliance(K)
            continue
        C = st.compliance(K)
        assert st.is_triangular(C)
        assert np.all((np.tril(C, -1) if upper else np.triu(C, 1)) == 0.0)
        scale = np.abs(C) @ np.abs(K)  # componentwise backward-error scale of the product
        assert np.all(np.abs(C @ K - np.eye(6)) <= 1e-12 * scale + 1e-12)
    assert worst_poles < 1e-5
    assert n_ill < 10


def test_compliance_general_triangular_and_singular() -> None:
    K = np.diag(st.PAPER_DIAGONAL) + np.triu(np.full((6, 6), 300.0), 1)
    C = st.compliance(K)
    assert np.all(np.tril(C, -1) == 0.0)
    np.testing.assert_allclose(C @ K, np.eye(6), atol=1e-12)
    CL = st.compliance(K.T)
    assert np.all(np.triu(CL, 1) == 0.0)
    np.testing.assert_allclose(CL, C.T, rtol=1e-12, atol=1e-18)
    S = np.diag(st.PAPER_DIAGONAL) + 10.0 * np.ones((6, 6))  # full (non-triangular)
    np.testing.assert_allclose(st.compliance(S) @ S, np.eye(6), atol=1e-12)
    with pytest.raises(ValueError, match="ill-conditioned"):
        st.compliance(np.diag([1.0, 1.0, 1.0, 1.0, 1.0, 0.0]))
    with pytest.raises(ValueError, match="ill-conditioned"):
        st.compliance(np.diag([1e13, 1, 1, 1, 1, 1.0]))


# ----------------------------------------------------------------------------- definiteness
def test_positive_definiteness() -> None:
    non_pd = st.symmetric_stiffness_2d(500.0, 750.0, -750.0)  # eigenvalues 625 -+ 757.5
    assert not st.is_positive_definite(non_pd)
    lam_min = 625.0 - math.sqrt(125.0**2 + 750.0**2)
    with pytest.raises(st.NotPositiveDefiniteError, match=f"{lam_min:.6g}"):
        st.require_positive_definite(non_pd)
    assert issubclass(st.NotPositiveDefiniteError, ValueError)
    pd = st.symmetric_stiffness_2d(500.0, 750.0, -500.0)
    assert st.is_positive_definite(pd) and st.symmetric_2d_is_positive_definite(500, 750, -500)
    st.require_positive_definite(pd)
    st.require_positive_definite(np.diag(st.PAPER_DIAGONAL))
    # eq. (lambda6) boundary k_yy k_zz = k_n^2: eigenvalue 0, not PD
    for kyy, kzz, kn in ((500.0, 500.0, -500.0), (500.0, 720.0, -600.0), (2.0, 8.0, 4.0)):
        assert kyy * kzz == kn * kn  # exactly representable boundary
        assert not st.symmetric_2d_is_positive_definite(kyy, kzz, kn)
        assert not st.is_positive_definite(st.symmetric_stiffness_2d(kyy, kzz, kn))
        assert st.symmetric_2d_is_positive_definite(kyy, kzz, 0.999 * kn)
        assert st.is_positive_definite(st.symmetric_stiffness_2d(kyy, kzz, 0.999 * kn))
    # 500*750 = kn^2 is not representable: kn rounds to a hair inside (eigenvalue ~1e-13 N/m);
    # is_positive_definite's tolerance (atol + rounding margin) still reports the boundary
    kn = -math.sqrt(500.0 * 750.0)
    assert not st.is_positive_definite(st.symmetric_stiffness_2d(500.0, 750.0, kn))
    assert not st.is_positive_definite(st.symmetric_stiffness_2d(500.0, 750.0, kn), atol=0.0)
    assert not st.symmetric_2d_is_positive_definite(-1.0, -1.0, 0.0)  # k_yy > 0 required
    big = np.diag(st.PAPER_DIAGONAL)
    big[X, RY] = big[RY, X] = 160.0  # 160^2 = 25600 > 500*50 = 25000: not PD
    assert not st.is_positive_definite(big)
    big[X, RY] = big[RY, X] = 150.0
    assert st.is_positive_definite(big)
    with pytest.raises(ValueError, match="symmetric"):
        st.is_positive_definite(st.paper_asymmetric_yz(20.0))


def test_stiffness_eigenvalues_non_triangular() -> None:
    K = st.symmetric_stiffness_2d(500.0, 750.0, -500.0)
    lam = np.sort(st.stiffness_eigenvalues(K).real)
    np.testing.assert_allclose(lam, 625.0 + np.array([-1, 1]) * math.hypot(125.0, 500.0))
    rot = np.array([[0.0, -1.0], [1.0, 0.0]])  # complex pair +-i
    np.testing.assert_allclose(np.sort_complex(st.stiffness_eigenvalues(rot)), [-1j, 1j])


# ----------------------------------------------------------------------------- 2-D (y, z)
def test_paper_asymmetric_matrices() -> None:
    printed = {20.0: -500.0, 30.0: -750.0, 60.0: -1500.0, 120.0: -3000.0}
    assert st.PAPER_INDUCTION_DESIGNS_MM == tuple(printed) and st.PAPER_COMMAND_DEPTH_M == 0.02
    for design, k in printed.items():
        K = st.paper_asymmetric_yz(design)
        np.testing.assert_array_equal(K, [[500.0, k], [0.0, 750.0]])
        np.testing.assert_allclose(
            K, st.asymmetric_induction_yz(design * MM, st.PAPER_COMMAND_DEPTH_M), rtol=1e-12
        )
        dy, fz = st.static_induction_yz(K, st.PAPER_COMMAND_DEPTH_M)
        assert dy == pytest.approx(design * MM, rel=1e-12) and fz == pytest.approx(15.0)
        # friction mu = 0.4: response between design - mu fz / k_yy and design
        dy_mu, fz_mu = st.static_induction_yz(K, st.PAPER_COMMAND_DEPTH_M, mu=0.4)
        assert fz_mu == pytest.approx(15.0)
        assert dy_mu == pytest.approx(design * MM - 0.4 * 15.0 / 500.0, rel=1e-12)
        assert design * MM - 0.4 * 15.0 / 500.0 - 1e-15 <= dy_mu < design * MM
    assert st.static_induction_yz(st.paper_asymmetric_yz(20.0), 0.02) == (
        pytest.approx(0.020, rel=1e-12), pytest.approx(15.0, rel=1e-12))
    # friction stronger than the drive: the peg does not move
    assert st.static_induction_yz(st.paper_asymmetric_yz(20.0), 0.02, mu=1.0) == (0.0, 15.0)
    # embedding in 6-D keeps the other axes at the paper diagonal
    K6 = st.embed_yz_block(st.paper_asymmetric_yz(60.0))
    assert K6[Y, Z] == -1500.0 and K6[Z, Y] == 0.0 and K6[Z, Z] == 750.0
    np.testing.assert_array_equal(np.diag(K6), [500, 500, 750, 50, 50, 50])
    assert np.count_nonzero(K6 - np.diag(np.diag(K6))) == 1
    np.testing.assert_array_equal(st.stiffness_eigenvalues(K6), [500, 500, 750, 50, 50, 50])


def test_symmetric_design_rule_and_saturation() -> None:
    Ks = st.symmetric_induction_yz(0.020, 0.020)
    np.testing.assert_allclose(Ks, [[500.0, -500.0], [-500.0, 1250.0]])
    assert st.is_positive_definite(Ks)
    dy, fz = st.static_induction_yz(Ks, 0.020)
    assert dy == pytest.approx(0.020, rel=1e-12) and fz == pytest.approx(15.0, rel=1e-12)
    for ind in (0.030, 0.060, 0.120):  # the rule stays PD at any induction: k_zz grows
        K = st.symmetric_induction_yz(ind, 0.020)
        assert st.is_positive_definite(K)
        assert np.linalg.det(K) == pytest.approx(500.0 * 15.0 / 0.020, rel=1e-9)
        assert st.static_induction_yz(K, 0.020) == (pytest.approx(ind), pytest.approx(15.0))
    # fixed diagonal [[500, kn], [kn, 750]]: 30 mm needs kn = -750, 750^2 > 500*750 -> not PD
    K30 = st.symmetric_stiffness_2d(500.0, 750.0, -750.0)
    assert not st.symmetric_2d_is_positive_definite(500.0, 750.0, -750.0)
    assert not st.is_positive_definite(K30)
    with pytest.raises(ValueError, match="contact lost"):
        st.static_induction_yz(K30, 0.020)  # fz = -750*0.03 + 750*0.02 = -7.5 N
    assert st.max_symmetric_induction_m(500.0, 750.0, 0.020) == pytest.approx(
        0.020 * math.sqrt(1.5), rel=1e-15)
    assert st.max_symmetric_induction_m(500.0, 750.0, 0.020) == pytest.approx(24.49e-3, abs=1e-5)
    # a fixed-diagonal PD 20 mm design induces 20 mm but only presses with 5 N
    assert st.static_induction_yz(st.symmetric_stiffness_2d(500.0, 750.0, -500.0), 0.02) == (
        pytest.approx(0.020), pytest.approx(5.0))
    # friction-limited lower end of a symmetric matrix (fz changes with dy)
    Kd = st.symmetric_stiffness_2d(500.0, 1000.0, -500.0)
    dy, fz = st.static_induction_yz(Kd, 0.02, mu=0.1)
    assert 500.0 * dy - 500.0 * 0.02 == pytest.approx(-0.1 * fz)  # f_y = -mu fz, balanced
    assert 0.0 < dy < 0.02 and fz == pytest.approx(-500.0 * dy + 1000.0 * 0.02)


# ----------------------------------------------------------------------------- geometry
@pytest.mark.parametrize(("r", "R"), PEGS)
@pytest.mark.parametrize("d_mm", [0.5, 1.0, 2.0, 5.0, 5.0 * math.sqrt(2.0), 10.0, 15.0, 19.9])
def test_centre_of_pressure_against_fine_grid(r: float, R: float, d_mm: float) -> None:
    d = d_mm * MM
    if d <= R - r:
        pytest.skip("inside the clearance")
    l_exact = st.centre_of_pressure_distance(d, r, R)
    assert l_exact > 0.0
    # required < 1 %; the quadrature agrees to ~1e-8 (6e-6 at the near-tangent 19.9 mm)
    assert l_exact == pytest.approx(_column_centroid_distance(d, r, R), rel=1e-4)


def test_centre_of_pressure_cases() -> None:
    for (r, R), d_mm in itertools.product(PEGS, (0.5, 2.0, 5.0, 5.0 * math.sqrt(2.0))):
        d = d_mm * MM  # 2-D grid check; (0.5 mm, both pegs) and (2 mm, 30 mm peg) have a < 0
        grid = _grid_centroid(r, R, np.array([d, 0.0]))
        assert st.centre_of_pressure_distance(d, r, R) == pytest.approx(-grid[0], rel=1e-2)
        assert abs(grid[1]) < 1e-6 and grid[0] < 0.0  # centroid on the side away from the hole
    r, R = PEGS[1]
    d = 2.0 * MM
    assert (d * d + r * r - R * R) / (2 * d) < 0.0  # radical chord beyond the peg centre
    assert st.centre_of_pressure_distance(r + R, r, R) == 0.0
    assert st.centre_of_pressure_distance(1.0, r, R) == 0.0
    # tends to the peg radius as the peg almost falls in (only a thin rim remains)
    assert 0.9 * r < st.centre_of_pressure_distance(R - r + 1e-6, r, R) <= r
    # equal radii: l = centroid of the crescent, still finite and positive
    assert st.centre_of_pressure_distance(1 * MM, r, r) == pytest.approx(
        _column_centroid_distance(1 * MM, r, r), rel=1e-4)
    with pytest.raises(ValueError, match="peg falls into the hole"):
        st.centre_of_pressure_distance(0.1 * MM, r, R)
    with pytest.raises(ValueError, match="peg falls into the hole"):
        st.centre_of_pressure_distance(0.0, r, r)


# ----------------------------------------------------------------------------- analytic design
def test_analytic_design_structure() -> None:
    c = st.analytic_cross_compliance(5 * MM, 4 * MM, 500.0, 0.02)
    assert c == pytest.approx(-5e-3 / (500.0 * 4e-3 * 0.02))
    K = st.analytic_design(5 * MM, 4 * MM, 0.02)
    off = K - np.diag(np.diag(K))
    mask = np.zeros((6, 6), dtype=bool)
    mask[X, RY] = mask[Y, RX] = True
    assert np.all(off[~mask] == 0.0) and np.all(off[mask] != 0.0)
    assert np.all(np.tril(K, -1) == 0.0) and st.is_triangular(K)
    np.testing.assert_allclose(np.diag(K), st.PAPER_DIAGONAL, rtol=1e-14)
    np.testing.assert_array_equal(st.stiffness_eigenvalues(K), np.diag(K))
    assert K[Y, RX] == pytest.approx(-c * 500.0 * 50.0, rel=1e-12)  # 3125 N/rad
    assert K[X, RY] == pytest.approx(-K[Y, RX], rel=1e-12)
    C = np.diag(1.0 / st.PAPER_DIAGONAL)
    C[Y, RX], C[X, RY] = c, -c
    np.testing.assert_allclose(st.compliance(K), C, rtol=1e-12, atol=1e-18)
    poles = st.admittance_poles(PAPER_M, PAPER_D, K)
    assert _match_max_rel_error(poles, st.block_triangular_modes(PAPER_M, PAPER_D, K)) < 1e-9


@pytest.mark.parametrize(("r", "R"), PEGS)
def test_analytic_design_moves_toward_hole_from_every_side(r: float, R: float) -> None:
    delta_set, depth = 5.0 * MM, 0.02
    K = st.analytic_design_for_peg(delta_set, r, R, depth)
    C = st.compliance(K)
    fz = st.PAPER_DIAGONAL[Z] * depth  # f_z = k_zz Delta L = 10 N
    l_set = st.centre_of_pressure_distance(delta_set, r, R)
    angles = np.arange(8) * np.pi / 4  # +x, diagonal, +y, ..., -y, diagonal
    for offset in (delta_set, delta_set * math.sqrt(2.0)):
        for ang in angles:
            u = np.array([math.cos(ang), math.sin(ang)])  # hole direction from the peg
            p_grid = _grid_centroid(r, R, offset * u)
            assert p_grid @ u < 0.0  # face rests on the side away from the hole
            dX = C @ _face_wrench(p_grid, fz)
            assert dX[:2] @ u > 0.0, (offset, ang, dX)  # induced motion toward the hole
            cross = dX[0] * u[1] - dX[1] * u[0]
            assert abs(cross) < 0.02 * np.linalg.norm(dX[:2])  # and along the hole direction
            # magnitude: delta_set * l / l_set (grid centroid within ~1 %)
            l_here = st.centre_of_pressure_distance(offset, r, R)
            assert np.linalg.norm(dX[:2]) == pytest.approx(delta_set * l_here / l_set, rel=2e-2)
            if offset == delta_set:  # exact: l = l_set gives |(dx, dy)| = delta_set
                dX_exact = C @ _face_wrench(-l_set * u, fz)
                np.testing.assert_allclose(dX_exact[:2], delta_set * u, rtol=1e-9, atol=1e-15)
                assert np.linalg.norm(dX_exact[:2]) == pytest.approx(delta_set, rel=1e-9)
    # the diagonal-only (RCC-like) design does not move the peg laterally at all
    dX_diag = st.compliance(np.diag(st.PAPER_DIAGONAL)) @ _face_wrench(np.array([0.0, -l_set]), fz)
    assert dX_diag[X] == 0.0 and dX_diag[Y] == 0.0


def test_analytic_design_values_for_paper_pegs() -> None:
    # K[Y, RX] = delta k_yy k_rxrx / (k_zz l Delta L) = 2.5 / l  (N/rad, l in m)
    for (r, R), d in ((PEGS[0], 5 * MM), (PEGS[1], 5 * MM), (PEGS[0], 7.0710678 * MM)):
        K = st.analytic_design_for_peg(d, r, R, 0.02)
        l_set = st.centre_of_pressure_distance(d, r, R)
        assert K[Y, RX] == pytest.approx(d * 500.0 * 50.0 / (500.0 * l_set * 0.02), rel=1e-12)
    with pytest.raises(ValueError, match="delta_set_m"):
        st.analytic_design_for_peg(30 * MM, *PEGS[0], 0.02)
    with pytest.raises(ValueError, match=r"delta_set_m.*peg falls into the hole"):
        st.analytic_design_for_peg(0.01 * MM, *PEGS[0], 0.02)


# ----------------------------------------------------------------------------- hunting
def test_hunting_width() -> None:
    e, rho = 3.0, 10 * MM
    assert st.hunting_width_m(np.diag(st.PAPER_DIAGONAL), e, rho) == pytest.approx(e / 500.0)
    K = st.analytic_design(5 * MM, 4 * MM, 0.02)
    c = st.analytic_cross_compliance(5 * MM, 4 * MM, 500.0, 0.02)
    assert st.hunting_width_m(K, e, rho) == pytest.approx(e / 500.0 + abs(c) * e * rho)
    assert st.hunting_width_m(K, 0.0, rho) == 0.0
    # the bound is the exact worst case over the error box: brute force over its 64 vertices
    rng = np.random.default_rng(7)
    signs = np.array(np.meshgrid(*[[-1.0, 1.0]] * 6)).reshape(6, -1)
    box = np.array([e, e, e, e * rho, e * rho, e * rho])[:, None] * signs
    for _ in range(20):
        Kr = np.diag(rng.uniform(50, 1000, 6)) + rng.uniform(-20, 20, (6, 6))
        brute = np.max(np.abs((st.compliance(Kr) @ box)[[X, Y]]))
        assert st.hunting_width_m(Kr, e, rho) == pytest.approx(brute, rel=1e-12)


# ----------------------------------------------------------------------------- dynamics
def test_block_triangular_modes_values() -> None:
    modes = st.block_triangular_modes(PAPER_M, PAPER_D, np.diag(st.PAPER_DIAGONAL))
    assert modes.shape == (6, 2) and modes.dtype == np.complex128
    # s^2 + 50 s + 500: real roots -25 +- sqrt(125); s^2 + 5 s + 50: -2.5 +- i sqrt(43.75)
    np.testing.assert_allclose(modes[X], [-25 + math.sqrt(125), -25 - math.sqrt(125)])
    np.testing.assert_allclose(modes[RX], [-2.5 + 1j * math.sqrt(43.75), -2.5 - 1j * 43.75**0.5])
    for row, (m, d, k) in zip(modes, zip(PAPER_M, PAPER_D, st.PAPER_DIAGONAL, strict=True),
                              strict=True):
        np.testing.assert_allclose(m * row**2 + d * row + k, 0.0, atol=1e-9)
    tiny = st.block_triangular_modes(np.ones(2), [50.0, 50.0], np.diag([1e-6, 1.0]))
    assert tiny[0, 0].real == pytest.approx(-2e-8, rel=1e-9)  # no cancellation
    K = st.embed_yz_block(st.paper_asymmetric_yz(120.0))
    poles = st.admittance_poles(PAPER_M, PAPER_D, K)
    assert _match_max_rel_error(poles, st.block_triangular_modes(PAPER_M, PAPER_D, K)) < 1e-9
    # non-triangular K: modes refused; poles differ from the uncoupled diagonal modes
    S = st.embed_yz_block(st.symmetric_stiffness_2d(500.0, 750.0, -750.0))
    with pytest.raises(ValueError, match="triangular"):
        st.block_triangular_modes(PAPER_M, PAPER_D, S)
    assert np.max(st.admittance_poles(PAPER_M, PAPER_D, S).real) > 0.0  # non-PD: unstable


# ----------------------------------------------------------------------------- bad input
def test_bad_input_raises_value_error_naming_argument() -> None:
    r, R = PEGS[0]
    cases = [
        (lambda: st.triangular_stiffness([np.nan] + [0.0] * 14), "off_diagonal"),
        (lambda: st.triangular_stiffness(np.zeros(14)), "off_diagonal"),
        (lambda: st.triangular_stiffness(np.zeros(15), [1.0] * 5), "diagonal"),
        (lambda: st.triangular_stiffness(np.zeros(15), [np.inf] * 6), "diagonal"),
        (lambda: st.triangular_stiffness(np.zeros(15), diagonal_floor=0.0), "diagonal_floor"),
        (lambda: st.triangular_stiffness(np.zeros(15), diagonal_floor=-1.0), "diagonal_floor"),
        (lambda: st.centre_of_pressure_distance(5 * MM, -r, R), "peg_radius_m"),
        (lambda: st.centre_of_pressure_distance(5 * MM, r, -R), "hole_radius_m"),
        (lambda: st.centre_of_pressure_distance(5 * MM, r, 0.9 * r), "hole_radius_m"),
        (lambda: st.centre_of_pressure_distance(-1 * MM, r, R), "offset_m"),
        (lambda: st.centre_of_pressure_distance(np.nan, r, R), "offset_m"),
        (lambda: st.centre_of_pressure_distance(0.01 * MM, r, R), "offset_m"),
        (lambda: st.compliance(np.zeros((6, 5))), "K"),
        (lambda: st.compliance(np.full((6, 6), np.nan)), "K"),
        (lambda: st.asymmetric_induction_yz(0.02, 0.0), "command_depth_m"),
        (lambda: st.symmetric_induction_yz(0.02, 0.02, contact_force_n=0.0), "contact_force_n"),
        (lambda: st.max_symmetric_induction_m(-500.0, 750.0, 0.02), "k_yy"),
        (lambda: st.static_induction_yz(np.eye(3), 0.02), "K2"),
        (lambda: st.static_induction_yz(st.paper_asymmetric_yz(20), 0.02, mu=-0.1), "mu"),
        (lambda: st.analytic_cross_compliance(5 * MM, 0.0, 500.0, 0.02), "l_set_m"),
        (lambda: st.analytic_design(5 * MM, 4 * MM, 0.02, [500.0, 0, 500, 50, 50, 50]),
         "diagonal"),
        (lambda: st.hunting_width_m(np.eye(6), -1.0, 0.01), "max_force_error_n"),
        (lambda: st.hunting_width_m(np.eye(2), 1.0, 0.01), "K"),
        (lambda: st.embed_yz_block(np.eye(3)), "block_2x2"),
        (lambda: st.admittance_poles(np.zeros(6), PAPER_D, np.eye(6)), "mass_diag"),
        (lambda: st.block_triangular_modes(PAPER_M, PAPER_D[:5], np.eye(6)), "damping_diag"),
        (lambda: st.is_triangular(np.eye(6), atol=-1.0), "atol"),
    ]
    for call, name in cases:
        with pytest.raises(ValueError, match=name):
            call()
