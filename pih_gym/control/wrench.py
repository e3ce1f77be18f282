"""Wrench at the peg tip from the wrist F/T sensor (paper eqs. (force), (m_peg)).

``f_peg = f_sensor`` and ``τ_peg = τ_sensor − l_e × f_sensor`` with ``l_e`` the vector from the
sensor to the tip (the paper writes the cross product as a matrix product). The result is in
world-aligned axes at the tip: the force and moment **the environment applies to the peg**.
"""

from __future__ import annotations

import numpy as np


def cross3(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a × b`` for 3-vectors; ``np.cross`` costs ~15 µs of axis handling per call, this ~1."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


def tip_wrench(
    sensor_wrench: np.ndarray,
    sensor_rotation: np.ndarray,
    sensor_to_tip_world: np.ndarray,
) -> np.ndarray:
    """Tip wrench ``[f (N), τ (N·m)]`` in world axes, shape (6,), eq. (m_peg).

    Args:
        sensor_wrench: tared sensor reading ``[f, τ]`` in the sensor frame, the wrench the
            environment applies to the tool, moved to the sensor point (6,).
        sensor_rotation: rotation of the sensor frame in the world (3, 3).
        sensor_to_tip_world: ``l_e``, tip position minus sensor position, world axes (3,) [m].
    """
    force = sensor_rotation @ sensor_wrench[:3]
    torque = sensor_rotation @ sensor_wrench[3:]
    out = np.empty(6)
    out[:3] = force
    out[3:] = torque - cross3(sensor_to_tip_world, force)
    return out


def tool_gravity_reading(
    mass_kg: float, com_in_sensor_m: np.ndarray, sensor_rotation: np.ndarray,
    gravity_world: np.ndarray,
) -> np.ndarray:
    """The wrist reading the tool's own weight produces, ``[f, τ]`` in the sensor frame (6,).

    ``f = Rᵀ m g`` (the weight pushes on the sensor), ``τ = c × f`` with ``c`` the tool's centre
    of mass in the sensor frame. Subtracting it before taring keeps the tool weight out of the
    tip wrench when the tool rotates.
    """
    force = sensor_rotation.T @ (mass_kg * gravity_world)
    out = np.empty(6)
    out[:3] = force
    out[3:] = cross3(com_in_sensor_m, force)
    return out


class SensorTare:
    """Removes the sensor's bias (and whatever weight is not modelled) by averaging the first
    readings.

    While taring, :meth:`apply` returns zeros. Paper/DESIGN.md: tare before contact.
    """

    def __init__(self, ticks: int) -> None:
        if ticks < 1:
            raise ValueError(f"tare ticks must be >= 1, got {ticks}")
        self.ticks = ticks
        self.reset()

    def reset(self) -> None:
        self._sum = np.zeros(6)
        self._count = 0
        self.offset: np.ndarray | None = None

    @property
    def done(self) -> bool:
        return self.offset is not None

    def apply(self, reading: np.ndarray) -> np.ndarray:
        """Tared reading (6,); accumulates the offset while not yet tared."""
        if self.offset is None:
            self._sum += reading
            self._count += 1
            if self._count >= self.ticks:
                self.offset = self._sum / self._count
            return np.zeros(6)
        return reading - self.offset
