"""Discrete admittance model, paper eq. (admmitance_formula): ``F = M ΔẌ + D ΔẊ + K ΔX``.

``F`` is the tip wrench (world axes, on the peg), ``ΔX = [Δx Δy Δz Δr_x Δr_y Δr_z]`` the
compliant displacement added to the command pose (m, rad). M and D are diagonal, K is any 6×6
matrix (triangular in this project). Discretised with backward (implicit) Euler at ``Ts``::

    (M/Ts² + D/Ts + K) ΔX[k+1] = F[k] + M (2ΔX[k] − ΔX[k−1]) / Ts² + D ΔX[k] / Ts

Backward Euler is A-stable: every mode that is stable in continuous time stays stable in the
update, at any Ts. With diagonal M, D and triangular K the system matrix is triangular, so the
modes are the per-axis ``m_i s² + d_i s + k_ii`` whatever the off-diagonal values — the
property the paper relies on (eq. condition6). Static limit: ``ΔX = K⁻¹ F``.

Two implementations of the same update: :meth:`Admittance.step` (numpy, one env, the
readable reference) and :func:`admittance_stage` (compiled, all envs of a batch, used by the
control tick). Both work on an :class:`AdmittanceState`, the batch's arrays or one env's rows.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numba
import numpy as np

from pih_gym.config import AdmittanceConfig


def row_views(state, index: int):
    """The same dataclass of arrays holding views of row ``index`` of every field (1-D fields
    become 1-element views, so in-place writes reach the batch)."""
    return type(state)(**{f.name: (a[index] if a.ndim > 1 else a[index:index + 1])
                          for f in fields(state) for a in (getattr(state, f.name),)})


class BatchRow:
    """Mixin: ``self.state`` is one row (views) of a batch's state dataclass.

    Pickling keeps the batch state and the row index, not the views (a pickled view would come
    back as a copy, cut off from the batch), and rebuilds the views on load.
    """

    def _bind_row(self, batch_state, index: int) -> None:
        self._batch_state = batch_state
        self._row = int(index)
        self.state = row_views(batch_state, self._row)

    def __getstate__(self) -> dict:
        attributes = self.__dict__.copy()
        attributes.pop("state", None)
        return attributes

    def __setstate__(self, attributes: dict) -> None:
        self.__dict__.update(attributes)
        self.state = row_views(self._batch_state, self._row)


@dataclass
class AdmittanceState:
    """Admittance state of ``n`` envs, shapes ``(n, 6)`` and ``(n, 6, 6)`` — or, from
    :func:`row_views`, one env's rows ``(6,)``, ``(6, 6)``."""

    displacement: np.ndarray  # ΔX[k] [m, rad]
    velocity: np.ndarray  # ΔẊ [m/s, rad/s]
    acceleration: np.ndarray  # ΔẌ [m/s², rad/s²]
    previous: np.ndarray  # ΔX[k−1]
    stiffness: np.ndarray  # K
    system_inverse: np.ndarray  # (M/Ts² + D/Ts + K)⁻¹

    @classmethod
    def zeros(cls, n: int) -> AdmittanceState:
        return cls(*(np.zeros((n, 6)) for _ in range(4)), np.zeros((n, 6, 6)),
                   np.zeros((n, 6, 6)))


class Admittance(BatchRow):
    """State ``(ΔX, ΔẊ, ΔẌ)`` of the admittance model, advanced once per control tick.

    Args:
        config: M and D.
        sampling_time_s: Ts [s].
        stiffness: the initial K (6, 6).
        rows: ``(batch state, index)``: the state lives in row ``index`` of a batch's arrays;
            default: a batch of one of its own.
    """

    def __init__(self, config: AdmittanceConfig, sampling_time_s: float, stiffness: np.ndarray,
                 rows: tuple[AdmittanceState, int] | None = None):
        self.config = config
        self.ts = float(sampling_time_s)
        self.mass = np.asarray(config.mass, dtype=float)
        self.damping = np.asarray(config.damping, dtype=float)
        self._m_over_ts2 = self.mass / self.ts**2
        self._d_over_ts = self.damping / self.ts
        self._bind_row(*(rows or (AdmittanceState.zeros(1), 0)))
        self.set_stiffness(stiffness)
        self.reset()

    @property
    def displacement(self) -> np.ndarray:
        """ΔX (6,) [m, rad] (a live view: copy it to keep a value)."""
        return self.state.displacement

    @property
    def velocity(self) -> np.ndarray:
        return self.state.velocity

    @property
    def acceleration(self) -> np.ndarray:
        return self.state.acceleration

    @property
    def stiffness(self) -> np.ndarray:
        return self.state.stiffness

    @property
    def _system_inverse(self) -> np.ndarray:
        return self.state.system_inverse

    @property
    def m_over_ts2(self) -> np.ndarray:
        """``M / Ts²`` (6,)."""
        return self._m_over_ts2

    @property
    def d_over_ts(self) -> np.ndarray:
        """``D / Ts`` (6,)."""
        return self._d_over_ts

    def reset(self) -> None:
        """Zero displacement, velocity and acceleration."""
        for name in ("displacement", "velocity", "acceleration", "previous"):
            getattr(self.state, name)[:] = 0.0

    def set_stiffness(self, stiffness: np.ndarray) -> None:
        """Use a new 6×6 stiffness K (N/m, N/rad, N, N·m/rad blocks) from the next tick on."""
        k = np.array(stiffness, dtype=float)
        if k.shape != (6, 6) or not np.all(np.isfinite(k)):
            raise ValueError(f"stiffness must be a finite 6x6 matrix, got shape {k.shape}")
        system = np.diag(self._m_over_ts2 + self._d_over_ts) + k
        try:
            inverse = np.linalg.inv(system)
        except np.linalg.LinAlgError as exc:
            raise ValueError("admittance update matrix M/Ts² + D/Ts + K is singular") from exc
        self.state.system_inverse[:] = inverse
        self.state.stiffness[:] = k

    def update_matrix(self) -> np.ndarray:
        """State-transition matrix (12, 12) of the update on ``[ΔX[k], ΔX[k−1]]`` with F = 0;
        its spectral radius < 1 means the discrete admittance is stable."""
        a = self._system_inverse
        top = np.hstack([a @ np.diag(2 * self._m_over_ts2 + self._d_over_ts),
                         -a @ np.diag(self._m_over_ts2)])
        bottom = np.hstack([np.eye(6), np.zeros((6, 6))])
        return np.vstack([top, bottom])

    def step(self, wrench: np.ndarray) -> np.ndarray:
        """Advance one tick under the tip wrench ``F`` (6,); returns the new ``ΔX`` (a copy)."""
        s = self.state
        x, x_prev = s.displacement, s.previous
        rhs = wrench + self._m_over_ts2 * (2.0 * x - x_prev) + self._d_over_ts * x
        x_new = s.system_inverse @ rhs
        velocity = (x_new - x) / self.ts
        s.acceleration[:] = (velocity - s.velocity) / self.ts
        s.velocity[:] = velocity
        s.previous[:] = x
        s.displacement[:] = x_new
        return x_new


@numba.njit(cache=True)
def admittance_stage(update, wrench, m_over_ts2, d_over_ts, ts, displacement, velocity,
                     acceleration, previous, system_inverse):
    """:meth:`Admittance.step` for every env ``i`` with ``update[i]``, in place: ``wrench``
    (n, 6), the state arrays of an :class:`AdmittanceState` (n, 6) / (n, 6, 6)."""
    rhs = np.empty(6)
    for i in range(wrench.shape[0]):
        if not update[i]:
            continue
        for k in range(6):
            x = displacement[i, k]
            rhs[k] = (wrench[i, k] + m_over_ts2[k] * (2.0 * x - previous[i, k])
                      + d_over_ts[k] * x)
        for k in range(6):
            x_new = 0.0
            for j in range(6):
                x_new += system_inverse[i, k, j] * rhs[j]
            x = displacement[i, k]
            v = (x_new - x) / ts
            acceleration[i, k] = (v - velocity[i, k]) / ts
            velocity[i, k] = v
            previous[i, k] = x
            displacement[i, k] = x_new
