"""The plants of lock-stepped envs, read and stepped together.

MuJoCo's Python API steps one ``MjData`` per call, so a batch of N plants costs N calls into
MuJoCo per control tick whatever is done around them. :class:`PlantBatch` makes everything
else one compiled call for all N plants: the robot-interface reads (joint angles, joint
velocities, the wrist reading with its noise; :meth:`Plant.read_robot_interface`) and the
torque saturation and state save before the physics, and the divergence check after it
(:meth:`Plant.step`). The arithmetic is the single plant's own compiled code, so each plant of
a batch is read and stepped bit for bit as it is alone.

The batch holds views of the plants' arrays (MuJoCo's state, the sensor noise and bias); it is
bound to a list of plants with :meth:`PlantBatch.bind`, which rebinds when the list holds other
plant objects (an env rebuilt for another clearance, an unpickled env). It is not pickled: a
copy rebinds on first use.
"""

from __future__ import annotations

from collections.abc import Sequence

import numba
import numpy as np
from numba.typed import List

from pih_gym.sim.plant import (
    DIVERGED_JOINT_SPEED_RAD_S,
    Plant,
    prepare_step,
    sensor_reading,
    state_is_bad,
)


@numba.njit(cache=True)
def _read_interfaces(active, qpos, qvel, sensordata, adr, noise_block, noise_next, noise_std,
                     bias, q_out, v_out, reading_out):
    """:meth:`Plant.read_robot_interface` of every plant ``i`` with ``active[i]`` into row
    ``i`` of the outputs; returns how many noise blocks were used up (to refill)."""
    spent = 0
    for i in range(active.shape[0]):
        if not active[i]:
            continue
        q_out[i, :] = qpos[i][:6]  # the arm's joints (the wrist gears' twists follow)
        v_out[i, :] = qvel[i][:6]
        std = noise_std[i]
        noisy = False
        for k in range(6):
            if std[k] > 0.0:
                noisy = True
        if noisy:
            row = noise_next[i]
            sensor_reading(sensordata[i], adr[i, 0], adr[i, 1], noise_block[i][row[0]], std,
                           bias[i], reading_out[i])
            row[0] += 1
            if row[0] == noise_block[i].shape[0]:
                spent += 1
        else:
            sensor_reading(sensordata[i], adr[i, 0], adr[i, 1], None, std, bias[i],
                           reading_out[i])
    return spent


@numba.njit(cache=True)
def _prepare_steps(active, torques, limits, ctrl, qpos, qvel, qpos_saved, qvel_saved):
    """The first part of :meth:`Plant.step` for every active plant: saturate its row of
    ``torques`` into ``ctrl``, save the state. Returns the first plant whose torques are not
    finite (nothing is changed from it on), or −1."""
    for i in range(active.shape[0]):
        if active[i] and not prepare_step(torques[i], limits[i], ctrl[i], qpos[i], qvel[i],
                                          qpos_saved[i], qvel_saved[i]):
            return i
    return -1


@numba.njit(cache=True)
def _states_bad(active, qpos, qvel, speed_limit, bad):
    """Sets ``bad[i]`` (already set: kept) when active plant ``i`` has a non-finite joint
    value or a joint speed above ``speed_limit`` (:meth:`Plant.step`'s check); returns
    whether any ``bad[i]`` is set."""
    any_bad = False
    for i in range(active.shape[0]):
        if active[i] and not bad[i]:
            bad[i] = state_is_bad(qpos[i], qvel[i], speed_limit)
        any_bad = any_bad or bad[i]
    return any_bad


@numba.njit(cache=True)
def _typed_list(arrays):
    """A numba typed list of the arrays of a tuple (views, not copies). Built in cached
    compiled code: appending from Python compiles the list's methods anew in every process
    (~0.6 s)."""
    typed = List()
    for a in arrays:
        typed.append(a)
    return typed


def _typed(arrays: list[np.ndarray]) -> List:
    return _typed_list(tuple(arrays))


class PlantBatch:
    """Reads and steps a list of :class:`Plant` (see the module docstring)."""

    def __init__(self) -> None:
        self.plants: list[Plant] = []

    def bind(self, plants: Sequence[Plant]) -> PlantBatch:
        """Use these plants (a no-op when they are the bound ones); returns self."""
        if len(plants) == len(self.plants) and all(
                a is b for a, b in zip(plants, self.plants, strict=True)):
            return self
        self.plants = list(plants)
        views = [plant.tick_views() for plant in self.plants]
        self._qpos = _typed([x.qpos for x in views])
        self._qvel = _typed([x.qvel for x in views])
        self._ctrl = _typed([x.ctrl for x in views])
        self._sensordata = _typed([x.sensordata for x in views])
        self._adr = np.array([[x.force_adr, x.torque_adr] for x in views], dtype=np.int64)
        self._noise_block = _typed([x.noise_block for x in views])
        self._noise_next = _typed([x.noise_next for x in views])
        self._noise_std = _typed([x.noise_std for x in views])
        self._bias = _typed([x.bias for x in views])
        self._limits = _typed([x.torque_limits for x in views])
        self._qpos_saved = _typed([x.qpos_saved for x in views])
        self._qvel_saved = _typed([x.qvel_saved for x in views])
        self._warnings = [x.instability_warnings for x in views]
        self._bad = np.zeros(len(views), dtype=bool)
        return self

    def __getstate__(self) -> dict:
        return {"plants": []}  # views of other objects' arrays: rebound on first use

    def read_robot_interface(self, active: np.ndarray, q_out: np.ndarray, v_out: np.ndarray,
                             reading_out: np.ndarray) -> None:
        """:meth:`Plant.read_robot_interface` of the plants with ``active[i]`` into row ``i``
        of the (n, 6) outputs (same values, same noise draws)."""
        if _read_interfaces(active, self._qpos, self._qvel, self._sensordata, self._adr,
                            self._noise_block, self._noise_next, self._noise_std, self._bias,
                            q_out, v_out, reading_out):
            for plant in self.plants:
                plant.refill_noise_if_spent()

    def step(self, torques: np.ndarray, active: np.ndarray, index: Sequence[int],
             diverged: np.ndarray) -> bool:
        """:meth:`Plant.step` of the plants with ``active[i]`` (``index`` lists them) under
        row ``i`` of ``torques`` (n, 6) float64 [N·m]; sets ``diverged[i]`` for those whose
        physics diverged (as :meth:`Plant.step` returning False) and returns whether any did.
        Raises ``ValueError`` naming the plant if a row of torques is not finite."""
        bad = _prepare_steps(active, torques, self._limits, self._ctrl, self._qpos, self._qvel,
                             self._qpos_saved, self._qvel_saved)
        if bad >= 0:
            raise ValueError(f"joint_torques of plant {bad} must be 6 finite values, got "
                             f"{torques[bad]!r}")
        any_diverged = False
        for i in index:
            plant = self.plants[i]
            if plant.diverged:
                diverged[i] = any_diverged = True
                continue
            warnings = self._warnings[i]
            warnings_before = warnings.number
            plant.advance_physics()
            if warnings.number > warnings_before:
                self._bad[i] = True
        if _states_bad(active, self._qpos, self._qvel, DIVERGED_JOINT_SPEED_RAD_S, self._bad):
            for i in np.flatnonzero(self._bad):
                if not self.plants[i].diverged:
                    self.plants[i].restore_after_divergence()
                diverged[i] = any_diverged = True
            self._bad[:] = False
        return any_diverged
