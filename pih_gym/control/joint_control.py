"""Acceleration-based joint control with a disturbance observer (paper Table III).

Per tick, with the joint command ``(θ_cmd, θ̇_cmd, θ̈_cmd)`` and the measured ``(θ, θ̇)``::

    θ̈_ref = θ̈_cmd + Kp (θ_cmd − θ) + Kd (θ̇_cmd − θ̇)           (Kp = 600 1/s², Kd = 50 1/s)
    "dob":             τ = I θ̈_ref + g(θ) + τ̂_dis                (I: nominal inertia, Table III)
    "computed_torque": τ = M(θ) θ̈_ref + C(θ, θ̇) θ̇ + g(θ) + τ̂_dis  (Pinocchio)
    τ̂_dis = LPF_g( τ_applied[k−1] − model(θ, θ̇, θ̈_meas) ),  θ̈_meas = (θ̇[k] − θ̇[k−1]) / Ts

``LPF_g`` is a first-order low-pass of cutoff g, discretised exactly for a held input
(``α = 1 − exp(−2π g Ts)``). The observer lumps what the model leaves out: inertia error,
Coriolis terms ("dob" mode), friction and the contact wrench — so a constant load is rejected
with zero steady-state error. Torques saturate at Table I; the observer sees the saturated
torque, so it does not wind up.

:meth:`JointController.torque` is the readable numpy path for one env (both modes);
:func:`joint_stage` is the ``"dob"`` law compiled for all envs of a batch (the control tick's
last stage), on the same :class:`JointState`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from pih_gym.config import JointControlConfig
from pih_gym.control.admittance import BatchRow
from pih_gym.control.robot_model import RobotModel


@dataclass
class JointState:
    """Joint-control state of ``n`` envs (or one env's rows, :func:`row_views`)."""

    disturbance: np.ndarray  # (n, 6) τ̂_dis [N·m]
    last_torque: np.ndarray  # (n, 6) τ applied at the last tick (saturated) [N·m]
    last_velocity: np.ndarray  # (n, 6) θ̇ at the last tick [rad/s]
    started: np.ndarray  # (n,) bool: the last-tick values exist
    saturated: np.ndarray  # (n, 6) bool: τ was clipped at this tick

    @classmethod
    def zeros(cls, n: int) -> JointState:
        return cls(np.zeros((n, 6)), np.zeros((n, 6)), np.zeros((n, 6)), np.zeros(n, bool),
                   np.zeros((n, 6), bool))


class JointController(BatchRow):
    """PD at acceleration level + disturbance observer + torque saturation."""

    def __init__(self, config: JointControlConfig, sampling_time_s: float, robot: RobotModel,
                 rows: tuple[JointState, int] | None = None):
        """``rows``: ``(batch state, index)`` to live in a batch's row (default: its own)."""
        self.config = config
        self.ts = float(sampling_time_s)
        self.robot = robot
        self.kp = np.asarray(config.kp, dtype=float)
        self.kd = np.asarray(config.kd, dtype=float)
        self.inertia = np.asarray(config.nominal_inertia, dtype=float)
        self.torque_limits = np.asarray(config.torque_limits_nm, dtype=float)
        self.alpha = 1.0 - math.exp(-2.0 * math.pi * config.filter_cutoff_hz * self.ts)
        self._bind_row(*(rows or (JointState.zeros(1), 0)))
        self.reset()

    def reset(self) -> None:
        s = self.state
        s.disturbance[:] = 0.0
        s.last_torque[:] = 0.0
        s.last_velocity[:] = 0.0
        s.started[:] = False
        s.saturated[:] = False

    @property
    def disturbance(self) -> np.ndarray:
        """τ̂_dis (6,) [N·m] (live view)."""
        return self.state.disturbance

    @property
    def saturated(self) -> np.ndarray:
        """Which torques were clipped at the last tick (6,) bool (live view)."""
        return self.state.saturated

    def _model_torque(
        self, q: np.ndarray, v: np.ndarray, a: np.ndarray, gravity: np.ndarray | None
    ) -> np.ndarray:
        if gravity is None:  # computed-torque mode
            return self.robot.inverse_dynamics(q, v, a)
        return self.inertia * a + gravity

    def torque(
        self,
        q: np.ndarray,
        v: np.ndarray,
        q_cmd: np.ndarray,
        v_cmd: np.ndarray,
        a_cmd: np.ndarray,
    ) -> np.ndarray:
        """Joint torques [N·m] (6,) for this tick, saturated at the Table I limits."""
        s = self.state
        gravity = None if self.config.mode == "computed_torque" else self.robot.gravity(q)
        if s.started[0]:
            measured_acc = (v - s.last_velocity) / self.ts
            raw = s.last_torque - self._model_torque(q, v, measured_acc, gravity)
            s.disturbance += self.alpha * (raw - s.disturbance)
        acc_ref = self.kp * (q_cmd - q) + self.kd * (v_cmd - v)
        if self.config.acceleration_feedforward:
            acc_ref = acc_ref + a_cmd
        tau = self._model_torque(q, v, acc_ref, gravity) + s.disturbance
        limited = np.clip(tau, -self.torque_limits, self.torque_limits)
        s.saturated[:] = limited != tau
        s.last_torque[:] = limited
        s.last_velocity[:] = v
        s.started[:] = True
        return limited


@numba.njit(cache=True)
def joint_stage(active, q, v, q_cmd, v_cmd, a_cmd, gravity, kp, kd, inertia, torque_limits,
                alpha, ts, feedforward, disturbance, last_torque, last_velocity, started,
                saturated, out_torque):
    """:meth:`JointController.torque` in ``"dob"`` mode for every env ``i`` with ``active[i]``:
    joint arrays (n, 6), ``gravity`` g(θ) at the measured joints (n, 6), the
    :class:`JointState` arrays updated in place, torques into ``out_torque`` (n, 6)."""
    for i in range(q.shape[0]):
        if not active[i]:
            continue
        for k in range(6):
            if started[i]:
                measured_acc = (v[i, k] - last_velocity[i, k]) / ts
                raw = last_torque[i, k] - (inertia[k] * measured_acc + gravity[i, k])
                disturbance[i, k] += alpha * (raw - disturbance[i, k])
            acc_ref = kp[k] * (q_cmd[i, k] - q[i, k]) + kd[k] * (v_cmd[i, k] - v[i, k])
            if feedforward:
                acc_ref = acc_ref + a_cmd[i, k]
            tau = inertia[k] * acc_ref + gravity[i, k] + disturbance[i, k]
            limited = min(max(tau, -torque_limits[k]), torque_limits[k])
            saturated[i, k] = limited != tau
            last_torque[i, k] = limited
            last_velocity[i, k] = v[i, k]
            out_torque[i, k] = limited
        started[i] = True
