"""The baseline stiffness designs (constant K, paper Sec. III-C), each from the env's
:class:`~pih_gym.envs.config.PegInHoleConfig`.

Conventions of :mod:`pih_gym.stiffness`: world axes at the tip, z up, wrench = what the
environment applies to the peg. :mod:`pih_gym.policies` turns a design into a constant action
with ``config.action.from_stiffness(K)``.

* ``analytic`` — the paper's design, eq. (equation_kinvyrx): ``C[y, r_x] = −C[x, r_y] =
  −δ_set / (k_zz l_set ΔL)`` with ``l_set`` the centre-of-pressure distance at ``δ_set`` (default
  5 mm, the paper's ±5 mm) and ΔL = ``config.command_depth_m``; upper triangular, only
  ``k_{x r_y}`` and ``k_{y r_x}`` non-zero.
* ``rcc`` — the paper's RCC-like baseline: a diagonal K whose compliance centre is the tip, so a
  lateral force displaces the position without changing the posture. Translational diagonal as
  the config's, rotational diagonal raised to the top of ``action.rotational_diagonal``.
* ``symmetric`` — a positive-definite symmetric K aiming at the same induction: per pair
  (x, r_y) and (y, r_x) the coupling ``k_n`` whose compliance cross term equals the analytic
  design's (:func:`symmetric_coupling_for_compliance`), clipped to the ``symmetric`` mode's PD
  margin.
* ``diagonal-zero`` — the config's diagonal, all off-diagonals 0.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from pih_gym import stiffness as st
from pih_gym.envs.actions import SYMMETRIC_PAIRS
from pih_gym.envs.config import PegInHoleConfig

__all__ = [
    "BASELINES", "DEFAULT_DELTA_SET_M", "SymmetricCoupling", "analytic_stiffness",
    "diagonal_zero_stiffness", "rcc_stiffness", "symmetric_coupling_for_compliance",
    "symmetric_design", "symmetric_stiffness",
]

DEFAULT_DELTA_SET_M = 0.005
"""δ_set of the analytic and symmetric designs on v0 and v1, the per-axis error ±5 mm [m]; an
env's own is its config's ``design_delta_set_m`` (v2: 5√2 mm, ``docs/fidelity/readings.md``)."""


def analytic_stiffness(config: PegInHoleConfig,
                       delta_set_m: float | None = None) -> np.ndarray:
    """The paper's analytic design for the config's peg, hole, ΔL and diagonal (6, 6), made for
    ``delta_set_m`` [m] (None: the config's ``design_delta_set_m``)."""
    scene = config.scene
    if delta_set_m is None:
        delta_set_m = config.design_delta_set_m
    return st.analytic_design_for_peg(delta_set_m, scene.peg_radius_m, scene.hole_radius_m,
                                      command_depth_m=config.command_depth_m,
                                      diagonal=config.action.diagonal)


def rcc_stiffness(config: PegInHoleConfig) -> np.ndarray:
    """RCC-like diagonal K (6, 6): compliance centre at the tip (no coupling between position and
    posture), translational diagonal = the config's, rotational diagonal = the top of
    ``config.action.rotational_diagonal`` so the posture holds while the position yields."""
    diagonal = np.array(config.action.diagonal, dtype=float)
    diagonal[3:] = config.action.rotational_diagonal[1]
    return np.diag(diagonal)


def diagonal_zero_stiffness(config: PegInHoleConfig) -> np.ndarray:
    """``diag(config.action.diagonal)``: no off-diagonal term (6, 6)."""
    return np.diag(np.array(config.action.diagonal, dtype=float))


def symmetric_coupling_for_compliance(k_a: float, k_b: float, c_ab: float) -> float:
    """Coupling ``k_n`` of a symmetric 2×2 stiffness ``[[k_a, k_n], [k_n, k_b]]`` whose
    compliance cross term is ``c_ab`` — the positive-definite root.

    The inverse of the block has ``C_ab = −k_n / (k_a k_b − k_n²)``, so ``k_n`` solves
    ``c_ab k_n² − k_n − c_ab k_a k_b = 0``:
    ``k_n = (1 − sqrt(1 + 4 c_ab² k_a k_b)) / (2 c_ab)`` (``k_n = 0`` for ``c_ab = 0``).
    This root always satisfies ``k_n² < k_a k_b`` (eq. lambda6: with ``s = sqrt(1 + 4 c² k_a k_b)``,
    ``(s − 1)² < s² − 1``); the other root never does. Any cross compliance is reachable, but
    ``k_n² → k_a k_b`` as ``|c_ab| → ∞`` and the direct compliances
    ``C_aa = k_b / (k_a k_b − k_n²)``, ``C_bb = k_a / (…)`` grow with it: the symmetric design
    buys its cross term by softening both axes. Units: ``k_a k_b`` and ``k_n²`` alike
    (e.g. N/m · N·m/rad and (N/rad)²), ``c_ab`` their reciprocal's square root (1/N).
    """
    a = float(k_a)
    b = float(k_b)
    c = float(c_ab)
    if not (math.isfinite(a) and math.isfinite(b) and a > 0.0 and b > 0.0):
        raise ValueError(f"k_a and k_b must be positive finite, got {k_a!r}, {k_b!r}")
    if not math.isfinite(c):
        raise ValueError(f"c_ab must be finite, got {c_ab!r}")
    if c == 0.0:
        return 0.0
    # (1 − s) / (2c) = −2 c a b / (1 + s): the second form has no cancellation for small c.
    return -2.0 * c * a * b / (1.0 + math.sqrt(1.0 + 4.0 * c * c * a * b))


@dataclass(frozen=True)
class SymmetricCoupling:
    """One coupling of the symmetric design: the pair (row, col) and its numbers."""

    pair: tuple[int, int]
    target_compliance: float
    """The analytic design's compliance cross term ``C[row, col]`` [1/N]."""
    k_n_exact: float
    """The PD root of :func:`symmetric_coupling_for_compliance` [N/rad]."""
    limit: float
    """The mode's bound ``symmetric_margin · sqrt(k_ii k_jj)`` [N/rad]."""
    k_n: float
    """``k_n_exact`` clipped to ±limit: the value used [N/rad]."""
    achieved_compliance: float
    """``C[row, col]`` of the symmetric K with ``k_n`` [1/N]."""

    @property
    def clipped(self) -> bool:
        return abs(self.k_n_exact) > self.limit


def symmetric_design(config: PegInHoleConfig, delta_set_m: float | None = None
                     ) -> tuple[np.ndarray, tuple[SymmetricCoupling, ...]]:
    """Symmetric PD K (6, 6) matching the analytic design's cross compliances ``C[x, r_y]`` and
    ``C[y, r_x]`` per 2×2 block (the blocks are decoupled: each pair shares no index with the
    other), each ``k_n`` clipped to the ``symmetric`` mode's margin; and the per-pair numbers."""
    target = st.compliance(analytic_stiffness(config, delta_set_m))
    diagonal = np.array(config.action.diagonal, dtype=float)
    k = np.diag(diagonal)
    couplings = []
    for r, c in SYMMETRIC_PAIRS:
        k_a, k_b = diagonal[r], diagonal[c]
        exact = symmetric_coupling_for_compliance(k_a, k_b, target[r, c])
        limit = config.action.symmetric_margin * math.sqrt(k_a * k_b)
        k_n = float(np.clip(exact, -limit, limit))
        k[r, c] = k[c, r] = k_n
        couplings.append(SymmetricCoupling((r, c), float(target[r, c]), exact, limit, k_n,
                                           -k_n / (k_a * k_b - k_n * k_n)))
    st.require_positive_definite(k)
    return k, tuple(couplings)


def symmetric_stiffness(config: PegInHoleConfig,
                        delta_set_m: float | None = None) -> np.ndarray:
    """The K of :func:`symmetric_design`."""
    return symmetric_design(config, delta_set_m)[0]


BASELINES: dict[str, Callable[[PegInHoleConfig], np.ndarray]] = {
    "analytic": analytic_stiffness,
    "rcc": rcc_stiffness,
    "symmetric": symmetric_stiffness,
    "diagonal-zero": diagonal_zero_stiffness,
}
"""Baseline name → stiffness design from the env config."""
