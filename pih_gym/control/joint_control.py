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
"""

from __future__ import annotations

import math

import numpy as np

from pih_gym.config import JointControlConfig
from pih_gym.control.robot_model import RobotModel


class JointController:
    """PD at acceleration level + disturbance observer + torque saturation."""

    def __init__(self, config: JointControlConfig, sampling_time_s: float, robot: RobotModel):
        self.config = config
        self.ts = float(sampling_time_s)
        self.robot = robot
        self.kp = np.asarray(config.kp, dtype=float)
        self.kd = np.asarray(config.kd, dtype=float)
        self.inertia = np.asarray(config.nominal_inertia, dtype=float)
        self.torque_limits = np.asarray(config.torque_limits_nm, dtype=float)
        self.alpha = 1.0 - math.exp(-2.0 * math.pi * config.filter_cutoff_hz * self.ts)
        self.reset()

    def reset(self) -> None:
        self.disturbance = np.zeros(6)
        self._last_torque: np.ndarray | None = None
        self._last_velocity: np.ndarray | None = None
        self.saturated = np.zeros(6, dtype=bool)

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
        gravity = None if self.config.mode == "computed_torque" else self.robot.gravity(q)
        if self._last_torque is not None and self._last_velocity is not None:
            measured_acc = (v - self._last_velocity) / self.ts
            raw = self._last_torque - self._model_torque(q, v, measured_acc, gravity)
            self.disturbance += self.alpha * (raw - self.disturbance)
        acc_ref = self.kp * (q_cmd - q) + self.kd * (v_cmd - v)
        if self.config.acceleration_feedforward:
            acc_ref = acc_ref + a_cmd
        tau = self._model_torque(q, v, acc_ref, gravity) + self.disturbance
        limited = np.clip(tau, -self.torque_limits, self.torque_limits)
        self.saturated = limited != tau
        self._last_torque = limited
        self._last_velocity = v.copy()
        return limited
