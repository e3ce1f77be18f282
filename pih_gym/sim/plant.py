"""The simulated plant: the MuJoCo arm, wrist F/T sensor, peg and plate.

The plant is the only place (with :mod:`pih_gym.sim.scene`) that knows MuJoCo. What a real robot
controller would get from it — joint positions, joint velocities and the raw wrist
force/torque reading — is its public *robot interface*. Everything else (tip and hole poses,
contact forces, external pushes) is *privileged* ground truth, for tests, rewards and plots;
the controller never reads it.

Wrist sensor convention: :meth:`Plant.wrist_reading` returns ``[f, τ]`` in the sensor frame
(the ``ft_sensor`` site at the flange face, z along the peg), the wrench **the tool exerts on
the sensor**, i.e. what a strain-gauge sensor between flange and tool measures. When the
environment pushes the peg with a wrench ``w``, the reading changes by ``+w`` (moved to the
sensor point): MuJoCo's ``force``/``torque`` sensors give the wrench of the parent (flange) on
the child (tool), whose change is ``−w``, and the plant flips that sign.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import mujoco
import numba
import numpy as np

from pih_gym.config import SceneConfig, SensorConfig, substeps_per_tick
from pih_gym.sim.face import validate_form_depth
from pih_gym.sim.gear import slip_step
from pih_gym.sim.pads import PadSlots
from pih_gym.sim.scene import (
    GEAR_JOINTS,
    HOLE_SITE,
    PLATE_BODY,
    SENSOR_SITE,
    TIP_SITE,
    TOOL_BODY,
    build_robot_spec,
    build_scene_spec,
    configure_compiled,
    face_pad_heights_m,
)

#: MuJoCo's warning kinds by index into ``MjData.warning``, named without the ``mjWARN_``
#: prefix, lower case (``badqacc``, ``contactfull``, ...).
WARNING_NAMES: dict[int, str] = {
    int(getattr(mujoco.mjtWarning, name)): name.removeprefix("mjWARN_").lower()
    for name in dir(mujoco.mjtWarning) if name.startswith("mjWARN_")
}
#: Joint speed [rad/s] above which the simulation is declared diverged.
DIVERGED_JOINT_SPEED_RAD_S = 100.0
#: Wrist readings' worth of standard normal draws taken from the plant's generator at once.
#: numpy's ``Generator`` fills an array value by value, so the readings get the very values
#: of one 6-value draw per reading, in the same order; only the generator runs ahead.
NOISE_BLOCK_READINGS = 64


@numba.njit(cache=True)
def prepare_step(tau, limits, ctrl, qpos, qvel, qpos_saved, qvel_saved):
    """Saturate ``tau`` into ``ctrl`` and save the state; False if ``tau`` is not finite."""
    for k in range(tau.shape[0]):
        if not np.isfinite(tau[k]):
            return False
    for k in range(tau.shape[0]):
        ctrl[k] = min(max(tau[k], -limits[k]), limits[k])
    qpos_saved[:] = qpos
    qvel_saved[:] = qvel
    return True


@numba.njit(cache=True)
def state_is_bad(qpos, qvel, speed_limit):
    """Any non-finite joint value, or a joint speed above ``speed_limit``: one pass."""
    for k in range(qpos.shape[0]):
        if not np.isfinite(qpos[k]):
            return True
    for k in range(qvel.shape[0]):
        if not abs(qvel[k]) <= speed_limit:  # also NaN
            return True
    return False


@numba.njit(cache=True)
def _read_interface(qpos, qvel, sensordata, force_adr, torque_adr, noise, noise_std, bias,
                    q_out, v_out, reading_out):
    q_out[:] = qpos[:6]  # the arm's joints (the wrist gears' twists follow)
    v_out[:] = qvel[:6]
    sensor_reading(sensordata, force_adr, torque_adr, noise, noise_std, bias, reading_out)


@numba.njit(cache=True)
def sensor_reading(sensordata, force_adr, torque_adr, noise, noise_std, bias, out):
    """``out = −[force, torque] + noise · std + bias`` (``noise`` None: no noise)."""
    for k in range(3):
        out[k] = -sensordata[force_adr + k]
        out[3 + k] = -sensordata[torque_adr + k]
    if noise is not None:
        for k in range(6):
            out[k] += noise[k] * noise_std[k]
    for k in range(6):
        out[k] += bias[k]


class TickViews(NamedTuple):
    """Live views of what one control tick of a :class:`Plant` reads and writes
    (:meth:`Plant.tick_views`): for code that reads and steps several plants in one compiled
    call (:class:`~pih_gym.sim.batch.PlantBatch`). Writing into the arrays changes the plant;
    the views stay valid until the plant is unpickled (a copy has its own)."""

    qpos: np.ndarray  # MjData.qpos (6,)
    qvel: np.ndarray  # MjData.qvel (6,)
    ctrl: np.ndarray  # MjData.ctrl (6,): the saturated torques of the step
    sensordata: np.ndarray  # MjData.sensordata
    force_adr: int  # address of the wrist force in ``sensordata``
    torque_adr: int  # address of the wrist torque
    noise_block: np.ndarray  # (NOISE_BLOCK_READINGS, 6) standard normal draws
    noise_next: np.ndarray  # (1,) int64: the next unused row of ``noise_block``
    noise_std: np.ndarray  # (6,) wrist noise std per channel
    bias: np.ndarray  # (6,) wrist bias
    torque_limits: np.ndarray  # (6,) motor torque limits [N·m]
    qpos_saved: np.ndarray  # the state before the last step (restored on divergence)
    qvel_saved: np.ndarray
    instability_warnings: mujoco.MjWarningStat  # live counter of MuJoCo's BADQACC warning


@dataclass(frozen=True)
class ContactSummary:
    """Peg–plate contact at this instant (privileged)."""

    count: int
    max_penetration_m: float
    wrench_on_peg_at_tip: np.ndarray  # (6,) world axes, about the tip [N, N·m]


def peg_contact_summary(
    model: mujoco.MjModel, data: mujoco.MjData, peg_geoms: set[int], tip: np.ndarray
) -> ContactSummary:
    """Contacts of the geoms ``peg_geoms``: count, deepest penetration, and their total wrench on
    the peg about the point ``tip`` (world axes)."""
    wrench = np.zeros(6)
    frame_force = np.zeros(6)
    depth = 0.0
    count = 0
    for i in range(data.ncon):
        con = data.contact[i]
        g1, g2 = int(con.geom[0]), int(con.geom[1])
        if g1 not in peg_geoms and g2 not in peg_geoms:
            continue
        count += 1
        depth = max(depth, -float(con.dist))
        mujoco.mj_contactForce(model, data, i, frame_force)
        frame = con.frame.reshape(3, 3)  # rows: normal, tangent1, tangent2
        force = frame.T @ frame_force[:3]  # world force on geom2 from geom1
        if g2 not in peg_geoms:  # the peg is geom1: it receives the opposite
            force = -force
        wrench[:3] += force
        wrench[3:] += np.cross(con.pos - tip, force)
    return ContactSummary(count=count, max_penetration_m=depth, wrench_on_peg_at_tip=wrench)


class GearSlip(NamedTuple):
    """:func:`slip_step`'s arguments but the state: the gear hinges' ``qpos`` addresses, their
    K1 [N·m/rad] (the compiled springs'), τ_s [N·m] and b/2 [rad]."""
    adr: np.ndarray
    stiffness: np.ndarray
    slip_torque: float
    half_travel: float


def _gear_slip(model: mujoco.MjModel, scene: SceneConfig) -> GearSlip | None:
    """The slip element's arguments when the wrist gears have lost motion; None otherwise
    (rigid gears, or springs alone)."""
    if scene.wrist_gear_stiffness_nm_rad is None or scene.wrist_gear_lost_motion_rad == 0.0:
        return None
    joints = [model.joint(name) for name in GEAR_JOINTS]
    return GearSlip(np.array([j.qposadr[0] for j in joints], dtype=np.int64),
                    model.jnt_stiffness[[j.id for j in joints]].copy(),
                    float(scene.wrist_gear_slip_torque_nm),
                    0.5 * scene.wrist_gear_lost_motion_rad)


class Plant:
    """MuJoCo simulation stepped one control period at a time.

    Args:
        scene: the scene configuration.
        sensor: wrist sensor noise and bias.
        sampling_time_s: control period; the physics does ``sampling_time_s / timestep_s``
            sub-steps per :meth:`step` (refused if that is not an integer).
        seed: seed of the sensor-noise generator.
    """

    def __init__(
        self,
        scene: SceneConfig | None = None,
        sensor: SensorConfig | None = None,
        sampling_time_s: float = 0.001,
        seed: int | None = None,
    ) -> None:
        self.scene = scene or SceneConfig()
        self.sensor = sensor or SensorConfig()
        self.substeps = substeps_per_tick(self.scene.timestep_s, sampling_time_s)
        self.sampling_time_s = sampling_time_s
        # Compiled from the XML text, as the controller's Pinocchio model is: both then read
        # the same (printed) numbers.
        self.model = mujoco.MjModel.from_xml_string(build_scene_spec(self.scene).to_xml())
        configure_compiled(self.model, self.scene)
        self.data = mujoco.MjData(self.model)
        # A disc face's pads meet the plate surface under them (chosen each tick).
        self._pad_slots = (PadSlots(self.model, self.data, self.scene)
                           if self.scene.face_pads == "disc" else None)
        self._face_form_depth_m = self.scene.face_form_depth_m
        self._gear_slip = _gear_slip(self.model, self.scene)
        self._rng = np.random.default_rng(seed)
        self._tool = self.model.body(TOOL_BODY).id
        self._plate = self.model.body(PLATE_BODY).id
        self._tip = self.model.site(TIP_SITE).id
        self._sensor_site = self.model.site(SENSOR_SITE).id
        self._hole = self.model.site(HOLE_SITE).id
        self._force_adr = self.model.sensor("ft_force").adr[0]
        self._torque_adr = self.model.sensor("ft_torque").adr[0]
        self._torque_limits = self.model.actuator_ctrlrange[:, 1].copy()
        self._peg_geoms = {
            g for g in range(self.model.ngeom) if self.model.geom_bodyid[g] == self._tool
        }
        self._bias = np.concatenate([self.sensor.force_bias_n, self.sensor.torque_bias_nm])
        self._noise_std = np.repeat(
            [self.sensor.force_noise_std_n, self.sensor.torque_noise_std_nm], 3
        )
        self._noisy = bool(np.any(self._noise_std > 0.0))
        self._qpos_saved = np.zeros(self.model.nq)
        self._qvel_saved = np.zeros(self.model.nv)
        self._noise_block = np.zeros((NOISE_BLOCK_READINGS, 6))
        self._noise_next = np.zeros(1, dtype=np.int64)  # next unused row of the block
        self._refill_noise()
        self._bind_data()
        self.diverged = False
        self._renderer: mujoco.Renderer | None = None
        self._renderer_size = (0, 0)
        self._viewer = None  # MuJoCo's passive viewer window, once shown
        self.reset()

    _DATA_VIEWS = ("_qpos", "_qvel", "_ctrl", "_sensordata", "_badqacc")

    def _bind_data(self) -> None:
        """Views of the MjData arrays the tick touches (each attribute access costs ~0.1 µs)
        and the live counter of instability warnings."""
        self._qpos, self._qvel, self._ctrl = self.data.qpos, self.data.qvel, self.data.ctrl
        self._sensordata = self.data.sensordata
        self._badqacc = self.data.warning[mujoco.mjtWarning.mjWARN_BADQACC]

    def __getstate__(self) -> dict:
        attributes = {k: v for k, v in self.__dict__.items() if k not in self._DATA_VIEWS}
        attributes["_renderer"] = None
        attributes["_viewer"] = None
        return attributes

    def __setstate__(self, attributes: dict) -> None:
        self.__dict__.update(attributes)
        self._bind_data()
        if self._pad_slots is not None:
            self._pad_slots.rebind(self.model, self.data)

    def tick_views(self) -> TickViews:
        """The arrays :meth:`read_robot_interface` and :meth:`step` work on (live views)."""
        return TickViews(self._qpos, self._qvel, self._ctrl, self._sensordata,
                         int(self._force_adr), int(self._torque_adr), self._noise_block,
                         self._noise_next, self._noise_std, self._bias, self._torque_limits,
                         self._qpos_saved, self._qvel_saved, self._badqacc)

    @staticmethod
    def robot_description(scene: SceneConfig | None = None) -> str:
        """MJCF text of the robot alone (arm, sensor, tool, peg): the controller's model source."""
        return build_robot_spec(scene or SceneConfig()).to_xml()

    # ------------------------------------------------------------------ lifecycle
    def reset(self, qpos: np.ndarray | None = None, seed: int | None = None) -> None:
        """Reset to the ``home`` keyframe (or ``qpos``) at rest."""
        if seed is not None:
            self._rng = np.random.default_rng(seed)
            self._refill_noise()
        mujoco.mj_resetDataKeyframe(self.model, self.data, self.model.key("home").id)
        if qpos is not None:
            q = np.asarray(qpos, dtype=float)
            if q.shape != (6,) or not np.all(np.isfinite(q)):
                raise ValueError(f"qpos must be 6 finite joint angles, got {qpos!r}")
            self.data.qpos[:6] = q
        if self._gear_slip is not None:
            self.model.qpos_spring[self._gear_slip.adr] = 0.0
        mujoco.mj_forward(self.model, self.data)
        self.update_pad_slots()
        self.diverged = False

    def update_pad_slots(self) -> None:
        """A disc face's pads to the plate surfaces under them (:mod:`pih_gym.sim.pads`):
        before each tick's physics and after the peg or plate is moved; a no-op for v0's ring
        face. Public for a batch that steps the plant."""
        if self._pad_slots is not None:
            self._pad_slots.update()

    @property
    def time_s(self) -> float:
        """Simulated time since reset [s]."""
        return float(self.data.time)

    def step(self, joint_torques: np.ndarray) -> bool:
        """Apply joint torques [N·m] for one control period; returns False if physics diverged.

        Torques are saturated at the motors' limits (paper Table I). After a divergence (NaN,
        a MuJoCo instability warning, or joint speeds above 100 rad/s) the state is reset to
        the last finite state and :attr:`diverged` stays True until :meth:`reset`.
        """
        tau = joint_torques
        if not (isinstance(tau, np.ndarray) and tau.dtype == np.float64 and tau.shape == (6,)):
            tau = np.asarray(joint_torques, dtype=float)
        if tau.shape != (6,) or not prepare_step(tau, self._torque_limits, self._ctrl,
                                                 self._qpos, self._qvel, self._qpos_saved,
                                                 self._qvel_saved):
            raise ValueError(f"joint_torques must be 6 finite values, got {joint_torques!r}")
        if self.diverged:
            return False
        warnings_before = self._badqacc.number
        self.advance_physics()
        if self._badqacc.number > warnings_before or state_is_bad(
                self._qpos, self._qvel, DIVERGED_JOINT_SPEED_RAD_S):
            self.restore_after_divergence()
            return False
        return True

    def advance_physics(self) -> None:
        """One control period of physics on the current controls: the pads' slots, then the
        sub-steps (in C; one at a time, each after the gears' slip step, when the wrist gears
        have lost motion). Public for a batch that steps the plant."""
        self.update_pad_slots()
        if self._gear_slip is None:
            mujoco.mj_step(self.model, self.data, self.substeps)
            return
        for _ in range(self.substeps):
            slip_step(self._qpos, self.model.qpos_spring, *self._gear_slip)
            mujoco.mj_step(self.model, self.data)

    def restore_after_divergence(self) -> None:
        """Mark the plant diverged and go back to the state saved before the step (what
        :meth:`step` does on a divergence; public for a batch that steps the plant)."""
        self.diverged = True
        self._qpos[:], self._qvel[:] = self._qpos_saved, self._qvel_saved
        self.data.qacc[:] = 0.0
        mujoco.mj_forward(self.model, self.data)

    def warning_counts(self) -> dict[str, int]:
        """MuJoCo's warnings since the last :meth:`reset` (instability, full contact or
        constraint buffers, bad inertia...): count by name, only the kinds that occurred."""
        return {name: int(self.data.warning[index].number)
                for index, name in WARNING_NAMES.items() if self.data.warning[index].number}

    def set_hole(
        self,
        offset_m: tuple[float, float] | np.ndarray,
        tilt_rad: tuple[float, float] | np.ndarray = (0.0, 0.0),
    ) -> None:
        """Move the plate so the true hole is ``offset_m`` (x, y) from the nominal one, tilted
        by ``tilt_rad`` about world x and y (the scene's fields, changed without recompiling).
        Call before :meth:`reset` or while the peg is clear of the plate."""
        offset = np.asarray(offset_m, dtype=float)
        tilt = np.asarray(tilt_rad, dtype=float)
        if offset.shape != (2,) or tilt.shape != (2,) or not np.all(np.isfinite([*offset, *tilt])):
            raise ValueError(f"hole offset and tilt must be 2 finite values each, got "
                             f"{offset_m!r}, {tilt_rad!r}")
        x, y, z = self.scene.nominal_hole_position_m
        self.model.body_pos[self._plate] = [x + offset[0], y + offset[1], z]
        quat = np.zeros(4)
        mujoco.mju_euler2Quat(quat, np.array([tilt[0], tilt[1], 0.0]), "xyz")
        self.model.body_quat[self._plate] = quat
        mujoco.mj_kinematics(self.model, self.data)
        self.update_pad_slots()

    @property
    def face_form_depth_m(self) -> float:
        """Depth [m] of the face's dome or dish now (``scene.face_form``; 0 for a flat face)."""
        return self._face_form_depth_m

    def set_face_form(self, depth_m: float) -> None:
        """Give the face's dome or dish (``scene.face_form``) the depth ``depth_m`` [m] (a new
        part, without recompiling): moves the disc pads onto the formed face. Call before
        :meth:`reset` or while the peg is clear of the plate."""
        if self.scene.face_pads != "disc" or self.scene.face_form == "flat":
            raise ValueError(f"set_face_form needs scene.face_pads='disc' and face_form 'dome' "
                             f"or 'dish', got {self.scene.face_pads!r}, "
                             f"{self.scene.face_form!r}")
        depth = validate_form_depth(depth_m)
        assert self._pad_slots is not None
        self.model.geom_pos[self._pad_slots.pad_geoms, 2] = face_pad_heights_m(self.scene, depth)
        self._face_form_depth_m = depth
        mujoco.mj_kinematics(self.model, self.data)
        self.update_pad_slots()

    def set_sensor_errors(self, noise_std: np.ndarray, bias: np.ndarray) -> None:
        """Per-channel white-noise std and constant bias of the wrist reading ``[f, τ]`` (6 each;
        N and N·m) for the episodes to come (the noise generator is the plant's seeded RNG)."""
        noise_std = np.asarray(noise_std, dtype=float)
        bias = np.asarray(bias, dtype=float)
        if noise_std.shape != (6,) or bias.shape != (6,) or not np.all(np.isfinite(noise_std)) \
                or not np.all(np.isfinite(bias)) or np.any(noise_std < 0):
            raise ValueError(f"sensor noise std must be 6 values >= 0 and bias 6 finite values, "
                             f"got {noise_std!r}, {bias!r}")
        self._noise_std[:] = noise_std  # in place: a PlantBatch holds these arrays
        self._bias[:] = bias
        self._noisy = bool(np.any(noise_std > 0.0))

    def set_friction(self, mu: float) -> None:
        """Coulomb friction coefficient of every peg–plate contact pair."""
        if not (np.isfinite(mu) and mu >= 0.0):
            raise ValueError(f"friction must be a finite value >= 0, got {mu!r}")
        self.model.pair_friction[:, :2] = mu

    # ------------------------------------------------------------------ robot interface
    def joint_positions(self, out: np.ndarray | None = None) -> np.ndarray:
        """Joint angles θ [rad] (encoders), shape (6,): a copy, or written into ``out``."""
        if out is None:
            return self._qpos[:6].copy()
        out[:] = self._qpos[:6]
        return out

    def joint_velocities(self, out: np.ndarray | None = None) -> np.ndarray:
        """Joint velocities θ̇ [rad/s], shape (6,): a copy, or written into ``out``."""
        if out is None:
            return self._qvel[:6].copy()
        out[:] = self._qvel[:6]
        return out

    def wrist_reading(self, out: np.ndarray | None = None) -> np.ndarray:
        """Raw wrist F/T reading ``[f (N), τ (N·m)]`` in the sensor frame, with bias and noise
        (a new array, or written into ``out`` (6,)).

        The wrench the tool exerts on the sensor (see the module docstring); includes the tool's
        weight, so a controller must tare it. The noise is ``std · z`` with ``z`` standard
        normal draws from the plant's generator (6 per reading, none when every std is 0).
        """
        if out is None:
            out = np.empty(6)
        noise = self._noise_block[self._noise_next[0]] if self._noisy else None
        sensor_reading(self._sensordata, self._force_adr, self._torque_adr, noise,
                       self._noise_std, self._bias, out)
        if self._noisy:
            self._advance_noise()
        return out

    def read_robot_interface(self, q_out: np.ndarray, v_out: np.ndarray,
                             reading_out: np.ndarray) -> None:
        """:meth:`joint_positions`, :meth:`joint_velocities` and :meth:`wrist_reading` (in
        this order, same noise draws) into the three (6,) arrays, in one call."""
        noise = self._noise_block[self._noise_next[0]] if self._noisy else None
        _read_interface(self._qpos, self._qvel, self._sensordata, self._force_adr,
                        self._torque_adr, noise, self._noise_std, self._bias, q_out, v_out,
                        reading_out)
        if self._noisy:
            self._advance_noise()

    def _advance_noise(self) -> None:
        """One reading's draws used: the next row, or a new block when this one is spent."""
        self._noise_next[0] += 1
        self.refill_noise_if_spent()

    def refill_noise_if_spent(self) -> None:
        """A new block when every row of this one has been used (a :class:`PlantBatch`
        advances the row in compiled code and calls this after)."""
        if self._noise_next[0] == NOISE_BLOCK_READINGS:
            self._refill_noise()

    def _refill_noise(self) -> None:
        self._rng.standard_normal(out=self._noise_block)
        self._noise_next[0] = 0

    # ------------------------------------------------------------------ privileged
    def tip_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """True peg-tip position [m] and rotation matrix (tool axes) in the world frame."""
        return (
            self.data.site_xpos[self._tip].copy(),
            self.data.site_xmat[self._tip].reshape(3, 3).copy(),
        )

    def sensor_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """True sensor-site position [m] and rotation matrix in the world frame."""
        return (
            self.data.site_xpos[self._sensor_site].copy(),
            self.data.site_xmat[self._sensor_site].reshape(3, 3).copy(),
        )

    def hole_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """True hole frame (origin on the plate surface at the hole axis) in the world frame."""
        return (
            self.data.site_xpos[self._hole].copy(),
            self.data.site_xmat[self._hole].reshape(3, 3).copy(),
        )

    def tip_velocity(self) -> np.ndarray:
        """True tip twist ``[v (m/s), ω (rad/s)]`` in world axes."""
        vel = np.zeros(6)
        mujoco.mj_objectVelocity(
            self.model, self.data, mujoco.mjtObj.mjOBJ_SITE, self._tip, vel, 0
        )
        return np.concatenate([vel[3:], vel[:3]])

    def apply_tip_wrench(self, wrench_world: np.ndarray) -> None:
        """Push the tool with ``[f, τ]`` (world axes) acting at the tip, until changed."""
        w = np.asarray(wrench_world, dtype=float)
        if w.shape != (6,) or not np.all(np.isfinite(w)):
            raise ValueError(f"wrench_world must be 6 finite values, got {wrench_world!r}")
        lever = self.data.site_xpos[self._tip] - self.data.xipos[self._tool]
        self.data.xfrc_applied[self._tool, :3] = w[:3]
        self.data.xfrc_applied[self._tool, 3:] = w[3:] + np.cross(lever, w[:3])

    def render(self, width: int = 480, height: int = 360, camera: str = "closeup") -> np.ndarray:
        """An RGB image (height, width, 3) uint8 from a scene camera (needs an OpenGL backend:
        set ``MUJOCO_GL=egl`` or ``osmesa`` when headless; without one, ``RuntimeError``
        saying so)."""
        if self._renderer is None or self._renderer_size != (width, height):
            if self._renderer is not None:
                self._renderer.close()
                self._renderer = None
            try:
                self._renderer = mujoco.Renderer(self.model, height=height, width=width)
            except mujoco.FatalError as exc:
                raise RuntimeError(
                    "rendering needs an OpenGL backend: set MUJOCO_GL=egl (or osmesa) in the "
                    "environment before Python imports mujoco, with its system libraries "
                    "installed (Debian: libegl1 libegl-mesa0 libgl1-mesa-dri libopengl0); "
                    f"MuJoCo said: {exc}") from exc
            self._renderer_size = (width, height)
        self._renderer.update_scene(self.data, camera=camera)
        return self._renderer.render().copy()

    def show(self) -> None:
        """Open MuJoCo's viewer on this plant (first call) and show the current state; needs a
        display (``RuntimeError`` naming ``DISPLAY`` / ``WAYLAND_DISPLAY`` otherwise)."""
        if self._viewer is None:
            import os

            import mujoco.viewer

            if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
                raise RuntimeError('render_mode="human" needs a display (DISPLAY or '
                                   'WAYLAND_DISPLAY); use render_mode="rgb_array" headless')
            self._viewer = mujoco.viewer.launch_passive(self.model, self.data)
        self._viewer.sync()

    def close(self) -> None:
        """Release the offscreen renderer and close the viewer, if any."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None

    def contact_summary(self) -> ContactSummary:
        """Peg–plate contacts: count, deepest penetration, and their total wrench on the peg
        about the tip (world axes)."""
        return peg_contact_summary(
            self.model, self.data, self._peg_geoms, self.data.site_xpos[self._tip]
        )
