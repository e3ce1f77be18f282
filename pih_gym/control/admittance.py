"""Discrete admittance model, paper eq. (admmitance_formula): ``F = M ΔẌ + D ΔẊ + K ΔX``.

``F`` is the tip wrench (world axes, on the peg), ``ΔX = [Δx Δy Δz Δr_x Δr_y Δr_z]`` the
compliant displacement added to the command pose (m, rad). M and D are diagonal, K is any 6×6
matrix (triangular in this project). Discretised with backward (implicit) Euler at ``Ts``::

    (M/Ts² + D/Ts + K) ΔX[k+1] = F[k] + M (2ΔX[k] − ΔX[k−1]) / Ts² + D ΔX[k] / Ts

Backward Euler is A-stable: every mode that is stable in continuous time stays stable in the
update, at any Ts. With diagonal M, D and triangular K the system matrix is triangular, so the
modes are the per-axis ``m_i s² + d_i s + k_ii`` whatever the off-diagonal values — the
property the paper relies on (eq. condition6). Static limit: ``ΔX = K⁻¹ F``.
"""

from __future__ import annotations

import numpy as np

from pih_gym.config import AdmittanceConfig


class Admittance:
    """State ``(ΔX, ΔẊ, ΔẌ)`` of the admittance model, advanced once per control tick."""

    def __init__(self, config: AdmittanceConfig, sampling_time_s: float, stiffness: np.ndarray):
        self.config = config
        self.ts = float(sampling_time_s)
        self.mass = np.asarray(config.mass, dtype=float)
        self.damping = np.asarray(config.damping, dtype=float)
        self._m_over_ts2 = self.mass / self.ts**2
        self._d_over_ts = self.damping / self.ts
        self.set_stiffness(stiffness)
        self.reset()

    def reset(self) -> None:
        """Zero displacement, velocity and acceleration."""
        self.displacement = np.zeros(6)
        self.velocity = np.zeros(6)
        self.acceleration = np.zeros(6)
        self._previous = np.zeros(6)

    def set_stiffness(self, stiffness: np.ndarray) -> None:
        """Use a new 6×6 stiffness K (N/m, N/rad, N, N·m/rad blocks) from the next tick on."""
        k = np.array(stiffness, dtype=float)
        if k.shape != (6, 6) or not np.all(np.isfinite(k)):
            raise ValueError(f"stiffness must be a finite 6x6 matrix, got shape {k.shape}")
        system = np.diag(self._m_over_ts2 + self._d_over_ts) + k
        try:
            self._system_inverse = np.linalg.inv(system)
        except np.linalg.LinAlgError as exc:
            raise ValueError("admittance update matrix M/Ts² + D/Ts + K is singular") from exc
        self.stiffness = k

    def update_matrix(self) -> np.ndarray:
        """State-transition matrix (12, 12) of the update on ``[ΔX[k], ΔX[k−1]]`` with F = 0;
        its spectral radius < 1 means the discrete admittance is stable."""
        a = self._system_inverse
        top = np.hstack([a @ np.diag(2 * self._m_over_ts2 + self._d_over_ts),
                         -a @ np.diag(self._m_over_ts2)])
        bottom = np.hstack([np.eye(6), np.zeros((6, 6))])
        return np.vstack([top, bottom])

    def step(self, wrench: np.ndarray) -> np.ndarray:
        """Advance one tick under the tip wrench ``F`` (6,); returns the new ``ΔX``."""
        x, x_prev = self.displacement, self._previous
        rhs = wrench + self._m_over_ts2 * (2.0 * x - x_prev) + self._d_over_ts * x
        x_new = self._system_inverse @ rhs
        velocity = (x_new - x) / self.ts
        self.acceleration = (velocity - self.velocity) / self.ts
        self.velocity = velocity
        self._previous = x
        self.displacement = x_new
        return x_new
