"""Typed, frozen configuration of the plant, the controller and the admittance model.

Every default is the paper's value where the paper gives one (Tables I and III of "Design of
non-diagonal stiffness matrix for assembly task"), otherwise a documented estimate. Configs
validate at construction and raise :class:`ValueError` naming the field and the bad value;
they never rewrite a field. Make variants with :func:`dataclasses.replace`.

Units are SI and appear in field names (``_m``, ``_s``, ``_rad``, ``_nm``).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

from pih_gym.sim.face import (
    FACE_FORMS,
    FINISHES,
    MAX_FORM_DEPTH_M,
    combined_roughness_m,
    pad_layout,
)
from pih_gym.validation import (
    finite_vector,
    integer_at_least,
    non_negative,
    non_negative_vector,
    one_of,
    positive,
    positive_vector,
)

Vector6 = tuple[float, float, float, float, float, float]

#: Upper bound of ``SceneConfig.wrist_gear_lost_motion_rad`` [rad] (30× a strain-wave gear's).
MAX_GEAR_LOST_MOTION_RAD = 0.01

#: Paper Table I: maximum joint torque [N·m].
PAPER_TORQUE_LIMITS_NM: Vector6 = (68.5, 73.0, 27.5, 12.9, 11.0, 7.4)
#: Paper Table I: maximum joint velocity [rad/s].
PAPER_VELOCITY_LIMITS_RAD_S: Vector6 = (1.70, 1.59, 2.12, 2.26, 2.65, 4.56)
#: Paper Table I: link length from the previous joint [m].
PAPER_LINK_LENGTHS_M: Vector6 = (0.200, 0.130, 0.345, 0.100, 0.240, 0.080)


#: The layouts of the peg's face pads (:attr:`SceneConfig.face_pads`).
FACE_PADS: tuple[str, ...] = ("ring", "disc")


@dataclass(frozen=True)
class SceneConfig:
    """The physical scene: peg, plate with hole, friction and physics settings.

    The hole frame has its origin on the plate's top surface at the hole axis, z up. The
    *nominal* hole position is where the controller believes the hole is; the true hole is
    displaced from it by ``hole_offset_m`` (the paper's position error Δ(x, y)) and tilted by
    ``hole_tilt_rad``.
    """

    peg_diameter_m: float = 0.020
    """Peg diameter [m]; paper: 20 mm (and 30 mm)."""
    clearance_m: float = 40e-6
    """Diametral clearance, hole diameter minus peg diameter [m]; paper: 40 µm (420 µm)."""
    peg_length_m: float = 0.060
    """Length of the peg below the holder [m] (estimate)."""
    hole_depth_m: float = 0.030
    """Depth of the blind hole, = plate thickness [m] (estimate)."""
    chamfer_m: float = 0.0
    """Width of a 45° chamfer at the hole's rim [m]; 0: sharp edge (paper)."""
    nominal_hole_position_m: tuple[float, float, float] = (0.45, 0.0, 0.10)
    """World position of the nominal hole's centre on the plate surface [m]."""
    hole_offset_m: tuple[float, float] = (0.0, 0.0)
    """True minus nominal hole position in world x, y [m] (the position error)."""
    hole_tilt_rad: tuple[float, float] = (0.0, 0.0)
    """Tilt of the plate about world x and y [rad]."""
    with_hole: bool = True
    """False: a flat plate with no hole (the paper's induction simulation)."""
    friction: float = 0.4
    """Coulomb friction coefficient μ between peg and plate (paper's simulation: 0.4)."""
    timestep_s: float = 5e-4
    """Physics timestep [s]; must divide the control period (``docs/design.md``: 5e-4 is the
    cheapest step that keeps tight-clearance wedging right)."""
    contact_time_constant_s: float | None = None
    """Time constant of the peg–plate normal contact (MuJoCo's ``solref[0]``, critically
    damped) [s]: how stiff the face and the plate are at µm scale. None: two physics steps
    (1 ms at the default step), the stiffest MuJoCo resolves (``docs/design.md``). Measured normal
    deflection of the pressed face at 10 N (``docs/fidelity/``): 0.6–1.7 µm at 1 ms, 1.6 µm at
    2 ms, 2.9 µm at 3 ms, 6.1 µm at 5 ms; a machined metal face deflects ~0.1–1.6 µm (surface
    roughness; bulk elasticity alone 13–50 nm). Must be at least ``2 · timestep_s``."""
    pad_count: int = 36
    """Number of sphere pads on the v0 ring that carries the peg's bottom face (the contact
    study of ``docs/design.md``)."""
    pad_radius_m: float = 1e-3
    """Radius of each pad [m]; the pad ring sits at peg radius minus pad radius."""
    hole_segments: int = 16
    """Number of boxes whose inner faces are tangent to the hole radius."""
    ccd_tolerance: float = 1e-10
    """MuJoCo convex-collision tolerance; must be <= 1e-8 (``docs/design.md``)."""
    plate_half_size_m: float = 0.10
    """Half-size of the square plate [m]."""
    face_pads: str = "ring"
    """How the peg's face is carried: ``"ring"``, ``pad_count`` pads of ``pad_radius_m`` on one
    ring at the rim (v0's idealised face); ``"disc"``, pads on a polar grid of equal-area cells
    over the whole face plus a ring at its edge, each standing for its cell's area
    (:func:`pih_gym.sim.face.pad_layout`; ``docs/fidelity/parts.md``). Each disc pad pairs
    with the one plate surface under it."""
    pad_spacing_m: float = 3e-3
    """Spacing of the ``"disc"`` pads' grid [m] (the edge ring: 0.65 of it): 81 pads on the
    20 mm face, 129 on the 30 mm one. The centroid test of ``parts.md`` [T1] holds within 4 %
    at 3 mm (3 % at 2 mm, at 1.6× the physics cost)."""
    face_finish: str | None = None
    """Finish class of the peg's end face: ``"lapped"``, ``"ground"``, ``"turned"`` or
    ``"milled"`` (Ra 0.2, 0.4, 1.6, 3.2 µm; ``parts.md`` [R1]). With ``plate_finish`` it sets the
    rough-surface contact of the face pads (Greenwood–Williamson: normal stiffness = load / σ);
    None, with ``plate_finish`` None: v0's contact (``contact_time_constant_s``)."""
    plate_finish: str | None = None
    """Finish class of the plate's top (as ``face_finish``)."""
    contact_roughness_m: float | None = None
    """The combined roughness σ [m] of the face–plate pair, given directly (the sensitivity
    map); None: from the two finishes, ``1.25 √(Ra_face² + Ra_plate²)``. Exclusive with them."""
    peg_edge_break_m: float = 0.0
    """45° edge break of the peg's rim [m] (ISO 13715 practice 0.1–0.3 mm; ``parts.md`` [R4]):
    the face pads cover the disc of radius r − this, a cone joins it to the side wall. Needs
    ``face_pads="disc"`` when > 0. 0: a sharp rim (v0)."""
    face_form: str = "flat"
    """Form of the end face: ``"flat"``, ``"dome"`` (convex: the centre stands
    ``face_form_depth_m`` proud of the rim, toward the plate) or ``"dish"`` (concave, the
    centre recessed; what a lathe's facing leaves, ``parts.md`` [R5]). Needs ``"disc"`` pads."""
    face_form_depth_m: float = 0.0
    """Depth of the dome or dish [m] (>= 0; 0 for a flat face); parabolic in the radius."""
    wrist_joint_friction_nm: tuple[float, float, float] | None = None
    """Coulomb friction of joints 4, 5, 6 at the joint (gear output) side [N·m], MuJoCo's
    ``frictionloss``; None: the arm's 0.05 N·m estimate (``assets/README.md``) on every joint.
    A diagnostic option, off in v0 and v1: ``docs/fidelity/parts.md`` ("Wrist gear friction")
    gives the sourced values (0.3–3.3 N·m: an identified harmonic-drive wrist to a size-17
    strain-wave gear's backdriving torque). Each must be below the joint's torque limit of the
    paper's Table I (12.9, 11.0, 7.4 N·m), which the motor could not otherwise overcome."""
    wrist_gear_stiffness_nm_rad: tuple[float, float] | None = None
    """Torsional stiffness K1 [N·m/rad] of the gears of joints 4 and 5 (a strain-wave gear's
    low-torque stiffness; ``parts.md`` [R7]: 0.34–1.3 × 10⁴ for sizes 14–20). Each gear is a
    hinge at the wrist centre along its joint's axis, between link 6 and the tool, its spring in
    series with the slip element below (:mod:`pih_gym.sim.gear`); the encoders do not see the
    twist. None: rigid gears (v0, v1). A diagnostic option, off in v0 and v1."""
    wrist_gear_lost_motion_rad: float = 0.0
    """The gears' hysteresis loss b [rad]: the slip element's travel, ±b/2 (``parts.md``: 1
    arcmin = 2.9e-4 rad, ratio ≥ 80). Needs ``wrist_gear_stiffness_nm_rad``; at most 0.01 rad."""
    wrist_gear_slip_torque_nm: float = 0.0
    """Break-away torque τ_s [N·m] of the slip element (0: free play within ±b/2; ``parts.md``:
    0–0.96 N·m, the ±4 % of rated torque the lost motion is measured at)."""
    wrist_gear_damping_ratio: float = 0.05
    """Damping ratio ζ of each gear's mode (spring on the tool's inertia about the hinge): an
    implementation choice that keeps the spring stable at the physics step (``parts.md``)."""

    def __post_init__(self) -> None:
        positive("peg_diameter_m", self.peg_diameter_m)
        non_negative("clearance_m", self.clearance_m)
        positive("peg_length_m", self.peg_length_m)
        positive("hole_depth_m", self.hole_depth_m)
        non_negative("chamfer_m", self.chamfer_m)
        finite_vector("nominal_hole_position_m", self.nominal_hole_position_m, 3)
        finite_vector("hole_offset_m", self.hole_offset_m, 2)
        finite_vector("hole_tilt_rad", self.hole_tilt_rad, 2)
        non_negative("friction", self.friction)
        positive("timestep_s", self.timestep_s)
        if self.contact_time_constant_s is not None:
            positive("contact_time_constant_s", self.contact_time_constant_s)
            if self.contact_time_constant_s < 2.0 * self.timestep_s * (1.0 - 1e-12):
                raise ValueError(
                    "contact_time_constant_s must be at least 2 · timestep_s = "
                    f"{2.0 * self.timestep_s:g} s (MuJoCo cannot resolve a stiffer contact), "
                    f"got {self.contact_time_constant_s!r}")
        positive("pad_radius_m", self.pad_radius_m)
        positive("plate_half_size_m", self.plate_half_size_m)
        positive("ccd_tolerance", self.ccd_tolerance)
        if self.ccd_tolerance > 1e-8:
            raise ValueError(
                "ccd_tolerance must be <= 1e-8 (contact normals flip above), "
                f"got {self.ccd_tolerance}"
            )
        integer_at_least("pad_count", self.pad_count, 3)
        integer_at_least("hole_segments", self.hole_segments, 8)
        if 2.0 * self.pad_radius_m >= self.peg_radius_m:
            raise ValueError(
                f"pad_radius_m={self.pad_radius_m} is too large for peg radius {self.peg_radius_m}"
            )
        if self.chamfer_m >= self.hole_depth_m:
            raise ValueError(
                f"chamfer_m={self.chamfer_m} must be smaller than hole_depth_m={self.hole_depth_m}"
            )
        outer = self.hole_radius_m + self.chamfer_m + 0.002
        if self.plate_half_size_m < 2.0 * outer + max(abs(v) for v in self.hole_offset_m):
            raise ValueError(
                f"plate_half_size_m={self.plate_half_size_m} is too small for the hole"
            )
        if max(abs(v) for v in self.hole_tilt_rad) > 0.2:
            raise ValueError(f"hole_tilt_rad={self.hole_tilt_rad} exceeds 0.2 rad")
        self._validate_machined_face()

    def _validate_machined_face(self) -> None:
        """The v1 fields: finishes, roughness, face pads, edge break and form."""
        one_of("face_pads", self.face_pads, FACE_PADS)
        positive("pad_spacing_m", self.pad_spacing_m)
        for name in ("face_finish", "plate_finish"):
            value = getattr(self, name)
            if value is not None:
                one_of(name, value, FINISHES)
        if (self.face_finish is None) != (self.plate_finish is None):
            raise ValueError(f"face_finish and plate_finish go together (both a finish or both "
                             f"None), got {self.face_finish!r} and {self.plate_finish!r}")
        if self.contact_roughness_m is not None:
            positive("contact_roughness_m", self.contact_roughness_m)
            if self.face_finish is not None:
                raise ValueError("contact_roughness_m gives σ directly: leave face_finish and "
                                 f"plate_finish None, got {self.face_finish!r} and "
                                 f"{self.plate_finish!r}")
        if self.rough_contact:
            if self.face_pads != "disc":
                raise ValueError("a rough-surface contact (face_finish / contact_roughness_m) "
                                 f"needs face_pads='disc', got face_pads={self.face_pads!r}")
            if self.contact_time_constant_s is not None:
                raise ValueError("contact_time_constant_s sets v0's contact; a rough-surface "
                                 "contact sets its own: leave it None, got "
                                 f"{self.contact_time_constant_s!r}")
        non_negative("peg_edge_break_m", self.peg_edge_break_m)
        if self.peg_edge_break_m > 0.25 * self.peg_radius_m:
            raise ValueError(f"peg_edge_break_m={self.peg_edge_break_m!r} exceeds a quarter of "
                             f"the peg radius {self.peg_radius_m!r}")
        one_of("face_form", self.face_form, FACE_FORMS)
        non_negative("face_form_depth_m", self.face_form_depth_m)
        if self.face_form == "flat" and self.face_form_depth_m != 0.0:
            raise ValueError(f"face_form_depth_m={self.face_form_depth_m!r} needs face_form "
                             "'dome' or 'dish' (a flat face has no depth)")
        if self.face_form_depth_m > MAX_FORM_DEPTH_M:
            raise ValueError(f"face_form_depth_m={self.face_form_depth_m!r} exceeds "
                             f"{MAX_FORM_DEPTH_M:g} m (a form error, not a shape)")
        if self.face_pads == "ring" and (self.peg_edge_break_m > 0 or self.face_form != "flat"):
            raise ValueError("peg_edge_break_m and face_form need face_pads='disc' (the v0 ring "
                             "of pads has no face to shape)")
        if self.face_pads == "disc":
            pad_layout(self.face_radius_m, self.pad_radius_m, self.pad_spacing_m)
        if self.wrist_joint_friction_nm is not None:
            friction = non_negative_vector("wrist_joint_friction_nm",
                                           self.wrist_joint_friction_nm, 3)
            for joint, value, limit in zip((4, 5, 6), friction, PAPER_TORQUE_LIMITS_NM[3:],
                                           strict=True):
                if not value < limit:
                    raise ValueError(
                        f"wrist_joint_friction_nm={tuple(self.wrist_joint_friction_nm)!r}: "
                        f"joint {joint}'s {value!r} N·m is not below its torque limit "
                        f"{limit} N·m")
        self._validate_wrist_gears()

    def _validate_wrist_gears(self) -> None:
        """The gear compliance option's four fields."""
        non_negative("wrist_gear_lost_motion_rad", self.wrist_gear_lost_motion_rad)
        non_negative("wrist_gear_slip_torque_nm", self.wrist_gear_slip_torque_nm)
        non_negative("wrist_gear_damping_ratio", self.wrist_gear_damping_ratio)
        if self.wrist_gear_stiffness_nm_rad is None:
            if self.wrist_gear_lost_motion_rad > 0.0 or self.wrist_gear_slip_torque_nm > 0.0:
                raise ValueError(
                    "wrist_gear_lost_motion_rad and wrist_gear_slip_torque_nm need "
                    "wrist_gear_stiffness_nm_rad (the spring they are in series with), got "
                    f"lost motion {self.wrist_gear_lost_motion_rad!r} rad and slip torque "
                    f"{self.wrist_gear_slip_torque_nm!r} N·m with rigid gears")
            return
        positive_vector("wrist_gear_stiffness_nm_rad", self.wrist_gear_stiffness_nm_rad, 2)
        if self.wrist_gear_lost_motion_rad > MAX_GEAR_LOST_MOTION_RAD:
            raise ValueError(f"wrist_gear_lost_motion_rad={self.wrist_gear_lost_motion_rad!r} "
                             f"exceeds {MAX_GEAR_LOST_MOTION_RAD:g} rad (a strain-wave gear's "
                             "is ~3e-4)")
        for joint, limit in zip((4, 5), PAPER_TORQUE_LIMITS_NM[3:5], strict=True):
            if not self.wrist_gear_slip_torque_nm < limit:
                raise ValueError(f"wrist_gear_slip_torque_nm={self.wrist_gear_slip_torque_nm!r}"
                                 f" N·m is not below joint {joint}'s torque limit {limit} N·m")

    @property
    def rough_contact(self) -> bool:
        """Whether the face pads follow the rough-surface law (a finish or a roughness set)."""
        return self.face_finish is not None or self.contact_roughness_m is not None

    @property
    def contact_sigma_m(self) -> float | None:
        """The combined roughness σ [m] of the face's contact, None for v0's contact."""
        if self.contact_roughness_m is not None:
            return self.contact_roughness_m
        if self.face_finish is None or self.plate_finish is None:
            return None
        return combined_roughness_m(self.face_finish, self.plate_finish)

    @property
    def face_radius_m(self) -> float:
        """Radius of the flat part of the end face, r − ``peg_edge_break_m`` [m]."""
        return self.peg_radius_m - self.peg_edge_break_m

    @property
    def peg_radius_m(self) -> float:
        """Peg radius r [m]."""
        return 0.5 * self.peg_diameter_m

    @property
    def hole_radius_m(self) -> float:
        """Hole radius R = r + c/2 [m]."""
        return 0.5 * (self.peg_diameter_m + self.clearance_m)

    @property
    def true_hole_position_m(self) -> tuple[float, float, float]:
        """World position of the true hole centre on the plate surface [m]."""
        x, y, z = self.nominal_hole_position_m
        return (x + self.hole_offset_m[0], y + self.hole_offset_m[1], z)


@dataclass(frozen=True)
class SensorConfig:
    """Wrist force/torque sensor imperfections (both off by default)."""

    force_noise_std_n: float = 0.0
    """Standard deviation of white noise on each force channel [N]."""
    torque_noise_std_nm: float = 0.0
    """Standard deviation of white noise on each torque channel [N·m]."""
    force_bias_n: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """Constant bias on the force channels, sensor frame [N]."""
    torque_bias_nm: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """Constant bias on the torque channels, sensor frame [N·m]."""

    def __post_init__(self) -> None:
        non_negative("force_noise_std_n", self.force_noise_std_n)
        non_negative("torque_noise_std_nm", self.torque_noise_std_nm)
        finite_vector("force_bias_n", self.force_bias_n, 3)
        finite_vector("torque_bias_nm", self.torque_bias_nm, 3)


@dataclass(frozen=True)
class AdmittanceConfig:
    """Admittance model of eq. (admmitance_formula), ``F = M ΔẌ + D ΔẊ + K ΔX``.

    M and D are diagonal (paper Table III); K is set at run time.
    """

    mass: Vector6 = (1.0, 1.0, 1.0, 1.0, 1.0, 1.0)
    """Diagonal of M: kg for x, y, z; kg·m² for rx, ry, rz (paper Table III)."""
    damping: Vector6 = (50.0, 50.0, 50.0, 5.0, 5.0, 5.0)
    """Diagonal of D: N·s/m for x, y, z; N·m·s/rad for rx, ry, rz (paper Table III)."""

    def __post_init__(self) -> None:
        positive_vector("mass", self.mass)
        non_negative_vector("damping", self.damping)


JointControlMode = Literal["dob", "computed_torque"]


@dataclass(frozen=True)
class JointControlConfig:
    """Acceleration-based joint control with a disturbance observer (paper Table III).

    ``θ̈_ref = θ̈_cmd + Kp (θ_cmd − θ) + Kd (θ̇_cmd − θ̇)``; in ``"dob"`` mode
    ``τ = I θ̈_ref + g(θ) + τ̂_dis`` with the nominal diagonal inertia I, in
    ``"computed_torque"`` mode ``τ = M(θ) θ̈_ref + h(θ, θ̇) + τ̂_dis`` from Pinocchio. The
    disturbance ``τ̂_dis`` is the first-order low-pass (cutoff ``g``) of what the model does not
    explain. Torques saturate at Table I.
    """

    kp: Vector6 = (600.0,) * 6
    """Proportional gain [1/s²] (paper Table III)."""
    kd: Vector6 = (50.0,) * 6
    """Derivative gain [1/s] (paper Table III)."""
    nominal_inertia: Vector6 = (2.0, 1.0, 0.8, 0.25, 0.15, 0.05)
    """Nominal joint inertia I [kg·m²] (paper Table III)."""
    filter_cutoff_hz: float = 1.5
    """Cutoff g of the disturbance observer's first-order filter [Hz]: the paper's Table III
    value ("1.5", Hz, "derivative filter"), applied to the observer. Every reading was measured
    (``python -m pih_gym.experiments.observer_cutoff``, README): 1.5 Hz holds a flat face
    still on the plate (moment std 0.003 N·m) and converges to the static compliance within
    2 % in ~8 s; 15 Hz converges faster but rocks the face edge to edge at 3 Hz in contact
    (moment std 0.12 N·m); ≥ 150 Hz (incl. 1500 rad/s and 1.5 kHz) bounces on the plate."""
    mode: JointControlMode = "dob"
    """``"dob"`` (paper) or ``"computed_torque"`` (Pinocchio inverse dynamics)."""
    acceleration_feedforward: bool = False
    """Add the commanded joint acceleration θ̈_cmd to θ̈_ref. Off by default: the command's
    acceleration is the admittance's ``M⁻¹ F``, and feeding it forward closes a fast loop
    through the tool's inertia in the wrist reading that chatters in contact (measured)."""

    torque_limits_nm: Vector6 = PAPER_TORQUE_LIMITS_NM
    """Saturation of the joint torques [N·m] (paper Table I)."""
    velocity_limits_rad_s: Vector6 = PAPER_VELOCITY_LIMITS_RAD_S
    """Limit on the commanded joint velocity [rad/s] (paper Table I)."""

    def __post_init__(self) -> None:
        positive_vector("kp", self.kp)
        positive_vector("kd", self.kd)
        positive_vector("nominal_inertia", self.nominal_inertia)
        positive("filter_cutoff_hz", self.filter_cutoff_hz)
        one_of("mode", self.mode, ("dob", "computed_torque"))
        positive_vector("torque_limits_nm", self.torque_limits_nm)
        positive_vector("velocity_limits_rad_s", self.velocity_limits_rad_s)


@dataclass(frozen=True)
class ControllerConfig:
    """The 1 kHz admittance controller (paper Fig. blockdiagram)."""

    sampling_time_s: float = 0.001
    """Control period Ts [s] (paper Table III)."""
    admittance: AdmittanceConfig = field(default_factory=AdmittanceConfig)
    joint: JointControlConfig = field(default_factory=JointControlConfig)
    tare_ticks: int = 100
    """Ticks averaged to tare the wrist sensor (tool weight) before the motion starts."""
    ik_iterations: int = 1
    """Newton steps of inverse kinematics per tick, warm-started from the last command."""

    def __post_init__(self) -> None:
        positive("sampling_time_s", self.sampling_time_s)
        integer_at_least("tare_ticks", self.tare_ticks, 1)
        integer_at_least("ik_iterations", self.ik_iterations, 1)


def substeps_per_tick(timestep_s: float, sampling_time_s: float) -> int:
    """Number of physics steps per control tick; refuses a timestep that does not divide Ts."""
    positive("timestep_s", timestep_s)
    positive("sampling_time_s", sampling_time_s)
    ratio = sampling_time_s / timestep_s
    n = round(ratio)
    if n < 1 or abs(ratio - n) > 1e-9 * max(1.0, ratio):
        raise ValueError(
            f"timestep_s={timestep_s} does not divide the control period "
            f"sampling_time_s={sampling_time_s}"
        )
    return n


def parse_assignments(items: Sequence[str] | None, option: str) -> dict[str, Any]:
    """Command-line ``key=value`` pairs → dict; each value parsed as JSON when it parses
    (numbers, booleans, ``null``, lists, objects), else kept as a string. No ``eval``.
    ``option`` names the command-line option in the error for a malformed pair."""
    out: dict[str, Any] = {}
    for item in items or ():
        key, sep, text = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise ValueError(f"{option} entries must be key=value, got {item!r}")
        try:
            out[key] = json.loads(text)
        except json.JSONDecodeError:
            out[key] = text
    return out


def lists_to_tuples(value: Any) -> Any:
    """JSON lists (nested too, also inside objects: a section's dict of overrides) as tuples,
    the type the frozen configs use."""
    if isinstance(value, list):
        return tuple(lists_to_tuples(v) for v in value)
    if isinstance(value, dict):
        return {k: lists_to_tuples(v) for k, v in value.items()}
    return value
