"""Actions ↔ stiffness: scaling, round trips, stability guarantees and refusals (pure numpy)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from pih_gym import stiffness as st
from pih_gym.envs.actions import ACTION_MODES, SYMMETRIC_PAIRS, ActionScaling

TRIANGULAR_MODES = ("offdiag", "paper", "offdiag+diag")
SIZES = {"offdiag": 15, "paper": 2, "offdiag+diag": 21, "symmetric": 2}
ROWS, COLS = st.off_diagonal_indices(upper=True)


def _random_actions(size: int, n: int = 200, seed: int = 0) -> np.ndarray:
    """Uniform in [-1, 1], plus the 0 action and the two all-corner actions."""
    rng = np.random.default_rng(seed)
    return np.vstack([rng.uniform(-1.0, 1.0, (n, size)), np.zeros(size), np.ones(size),
                      -np.ones(size)])


@pytest.mark.parametrize("mode", ACTION_MODES)
def test_size_per_mode(mode):
    assert ActionScaling(mode=mode).size == SIZES[mode]


@pytest.mark.parametrize("mode", ACTION_MODES)
def test_action_stiffness_action_round_trip(mode):
    scaling = ActionScaling(mode=mode)
    for action in _random_actions(scaling.size):
        k = scaling.to_stiffness(action)
        assert k.shape == (6, 6)
        np.testing.assert_allclose(scaling.from_stiffness(k), action, rtol=0, atol=1e-12)


@pytest.mark.parametrize("mode", ACTION_MODES)
def test_stiffness_action_stiffness_round_trip(mode):
    """A K the mode can express is reproduced exactly from its action."""
    scaling = ActionScaling(mode=mode)
    for action in _random_actions(scaling.size, n=50, seed=1):
        k = scaling.to_stiffness(action)
        np.testing.assert_allclose(scaling.to_stiffness(scaling.from_stiffness(k)), k,
                                   rtol=1e-12, atol=1e-9)


def test_offdiag_blocks_have_their_own_ranges():
    scaling = ActionScaling(translational_range=300.0, coupling_range=4000.0,
                            rotational_range=70.0)
    k = scaling.to_stiffness(np.ones(15))
    for r, c in zip(ROWS, COLS, strict=True):
        expected = 300.0 if c < 3 else (4000.0 if r < 3 else 70.0)
        assert k[r, c] == pytest.approx(expected), (r, c)
    np.testing.assert_array_equal(np.tril(k, -1), 0.0)
    np.testing.assert_array_equal(np.diag(k), st.PAPER_DIAGONAL)


def test_paper_mode_sets_only_the_two_cross_terms():
    scaling = ActionScaling(mode="paper")
    k = scaling.to_stiffness(np.array([0.5, -0.25]))
    expected = np.diag(st.PAPER_DIAGONAL)
    expected[st.X, st.RY] = 0.5 * scaling.coupling_range
    expected[st.Y, st.RX] = -0.25 * scaling.coupling_range
    np.testing.assert_array_equal(k, expected)


def test_analytic_design_is_expressible_in_paper_and_offdiag_modes():
    k = st.analytic_design_for_peg(0.005, 0.010, 0.01002, 0.020)
    for mode in ("paper", "offdiag"):
        scaling = ActionScaling(mode=mode)
        np.testing.assert_allclose(scaling.to_stiffness(scaling.from_stiffness(k)), k,
                                   rtol=1e-12, atol=1e-9)


@pytest.mark.parametrize("mode", TRIANGULAR_MODES)
def test_triangular_modes_have_the_diagonal_as_eigenvalues(mode):
    scaling = ActionScaling(mode=mode)
    for action in _random_actions(scaling.size, seed=2):
        k = scaling.to_stiffness(action)
        assert st.is_triangular(k)
        eig = np.linalg.eigvals(k)
        np.testing.assert_allclose(eig.imag, 0.0, atol=1e-9)
        np.testing.assert_allclose(np.sort(eig.real), np.sort(np.diag(k)), rtol=1e-9)
        assert np.all(np.diag(k) > 0)
        np.testing.assert_array_equal(st.stiffness_eigenvalues(k), np.diag(k))


def test_symmetric_mode_is_positive_definite_for_every_action():
    scaling = ActionScaling(mode="symmetric")
    corners = np.array(list(itertools.product([-1.0, 1.0], repeat=2)))
    for action in np.vstack([_random_actions(2, n=500, seed=3), corners, 5.0 * corners]):
        k = scaling.to_stiffness(action)
        np.testing.assert_array_equal(k, k.T)
        assert np.linalg.eigvalsh(k)[0] > 0.0
        assert st.is_positive_definite(k)
        np.linalg.cholesky(k)


def test_symmetric_mode_limit_is_margin_times_geometric_mean():
    scaling = ActionScaling(mode="symmetric", symmetric_margin=0.9)
    k = scaling.to_stiffness(np.array([1.0, -1.0]))
    d = st.PAPER_DIAGONAL
    for sign, (r, c) in zip((1.0, -1.0), SYMMETRIC_PAIRS, strict=True):
        assert k[r, c] == pytest.approx(sign * 0.9 * np.sqrt(d[r] * d[c]))
        # 2x2 block: k_ii k_jj - k_n^2 = (1 - margin^2) k_ii k_jj > 0 (eq. lambda6).
        assert d[r] * d[c] - k[r, c] ** 2 == pytest.approx((1 - 0.81) * d[r] * d[c])


def test_offdiag_diag_keeps_the_diagonal_in_its_bounds():
    scaling = ActionScaling(mode="offdiag+diag", translational_diagonal=(150.0, 1500.0),
                            rotational_diagonal=(12.0, 120.0))
    low = np.array([150.0] * 3 + [12.0] * 3)
    high = np.array([1500.0] * 3 + [120.0] * 3)
    actions = _random_actions(21, n=300, seed=4)
    for action in np.vstack([actions, 3.0 * actions]):  # out-of-range actions are clipped
        diagonal = np.diag(scaling.to_stiffness(action))
        assert np.all(diagonal >= low - 1e-9) and np.all(diagonal <= high + 1e-9)
    np.testing.assert_allclose(np.diag(scaling.to_stiffness(-np.ones(21))), low)
    np.testing.assert_allclose(np.diag(scaling.to_stiffness(np.ones(21))), high)


@pytest.mark.parametrize("mode", ACTION_MODES)
def test_out_of_range_actions_are_clipped(mode):
    scaling = ActionScaling(mode=mode)
    action = np.random.default_rng(5).uniform(-3.0, 3.0, scaling.size)
    np.testing.assert_array_equal(scaling.to_stiffness(action),
                                  scaling.to_stiffness(np.clip(action, -1.0, 1.0)))


@pytest.mark.parametrize("mode", ACTION_MODES)
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_actions_raise(mode, bad):
    scaling = ActionScaling(mode=mode)
    action = np.zeros(scaling.size)
    action[-1] = bad
    with pytest.raises(ValueError, match="NaN or inf"):
        scaling.to_stiffness(action)


@pytest.mark.parametrize("mode", ACTION_MODES)
def test_wrong_action_size_raises(mode):
    scaling = ActionScaling(mode=mode)
    with pytest.raises(ValueError, match=f"{scaling.size} entries"):
        scaling.to_stiffness(np.zeros(scaling.size + 1))


def _with(entries: dict[tuple[int, int], float]) -> np.ndarray:
    k = np.diag(st.PAPER_DIAGONAL)
    for (r, c), v in entries.items():
        k[r, c] = v
    return k


@pytest.mark.parametrize(
    ("mode", "stiffness", "message"),
    [
        ("offdiag", _with({(st.RY, st.X): 10.0}), "lower-triangular"),
        ("paper", _with({(st.RY, st.X): 10.0}), "lower-triangular"),
        ("offdiag+diag", _with({(st.Z, st.X): 10.0}), "lower-triangular"),
        ("paper", _with({(st.X, st.Y): 10.0}), "only k_{x r_y} and k_{y r_x}"),
        ("offdiag", _with({(st.X, st.X): 400.0}), "fixes the diagonal"),
        ("paper", _with({(st.RZ, st.RZ): 60.0}), "fixes the diagonal"),
        ("offdiag", _with({(st.X, st.RY): 6000.0}), "outside the action ranges"),
        ("offdiag", _with({(st.X, st.Y): -1001.0}), "outside the action ranges"),
        ("offdiag+diag", _with({(st.X, st.X): 50.0}), "outside the action ranges"),
        ("offdiag+diag", _with({(st.RX, st.RX): 500.0}), "outside the action ranges"),
        ("symmetric", _with({(st.X, st.RY): 100.0}), r"K\[0,4\] = K\[4,0\]"),
        ("symmetric", _with({(st.X, st.RY): 200.0, (st.RY, st.X): 200.0}),
         "positive-definite range"),
        ("symmetric", _with({(st.X, st.Y): 10.0, (st.Y, st.X): 10.0}), "only the x–r_y and y–r_x"),
        ("symmetric", _with({(st.X, st.X): 400.0}), "fixes the diagonal"),
        ("offdiag", np.eye(5), "finite 6x6"),
        ("offdiag", np.full((6, 6), np.nan), "finite 6x6"),
    ],
)
def test_from_stiffness_refuses_inexpressible_stiffness(mode, stiffness, message):
    with pytest.raises(ValueError, match=message):
        ActionScaling(mode=mode).from_stiffness(stiffness)


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("mode", "Paper"),
        ("mode", "diag"),
        ("diagonal", (500.0, 500.0, 500.0)),
        ("diagonal", (500.0, 500.0, 0.0, 50.0, 50.0, 50.0)),
        ("diagonal", (500.0, 500.0, 500.0, 50.0, -50.0, 50.0)),
        ("diagonal", (500.0, 500.0, 500.0, 50.0, 50.0, np.nan)),
        ("translational_range", 0.0),
        ("translational_range", -1.0),
        ("coupling_range", np.inf),
        ("coupling_range", np.nan),
        ("rotational_range", 0.0),
        ("translational_diagonal", (2000.0, 100.0)),
        ("translational_diagonal", (0.0, 100.0)),
        ("rotational_diagonal", (10.0, 10.0)),
        ("rotational_diagonal", (10.0, np.inf)),
        ("symmetric_margin", 0.0),
        ("symmetric_margin", 1.0),
        ("symmetric_margin", 1.5),
        ("symmetric_margin", np.nan),
        ("translational_diagonal", (100.0,)),
        ("coupling_range", "5000"),
        ("rotational_range", True),
    ],
)
def test_bad_action_scaling_field_raises_naming_it(field, value):
    with pytest.raises(ValueError, match=field):
        ActionScaling(**{field: value})
