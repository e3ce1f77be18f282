"""Build the MuJoCo scene (arm + wrist sensor + peg + plate with hole) from a :class:`SceneConfig`.

The arm comes from ``assets/arm.xml``; this module adds what depends on the task:

* the **peg** on the tool body: a cylinder for the side walls, and sphere pads whose lowest
  points lie on the bottom face, so the face load is carried by the pads (``docs/design.md``:
  the plain cylinder–box contact gives a spurious flat-face moment and 63–83 % of the edge
  moment; the pads give 0.93–1.07). The ``tip`` site is the centre of the bottom face.
  ``face_pads="ring"`` (v0): ``pad_count`` pads on one ring at radius ``r − ρ``, the cylinder
  shortened by 0.1 mm. ``face_pads="disc"`` (v1, ``docs/fidelity/parts.md``): pads over the
  whole face (:func:`pih_gym.sim.face.pad_layout`) on the face's form (dish or dome), each with
  the rough-surface law of its cell's area (:func:`configure_compiled`); with an edge break
  ``e`` the face is the disc ``r − e``, a ring of capsules along the 45° cone joins it to the
  cylinder, which starts ``e`` above the face;
* the **plate**: a body at the true hole pose whose frame has its origin on the top surface at the
  hole axis, z up. The hole is ``hole_segments`` boxes whose inner faces are tangent to the hole
  radius R (a polygon circumscribing the circle), inside a square frame of four boxes, over a
  bottom slab (a blind hole of depth ``hole_depth_m``). An optional 45° chamfer adds a ring of
  sloped boxes. With ``with_hole=False`` the plate is a single flat box.
* with ``wrist_gear_stiffness_nm_rad``, the **gears** of joints 4 and 5 (the plant's scene
  only: the controller's model stays rigid): two hinges at the wrist centre along those joints'
  axes at ``home``, between link 6 and the tool, each a spring with its mode's damping (set in
  :func:`configure_compiled`) whose rest angle the plant moves as the slip element
  (:mod:`pih_gym.sim.gear`).

Contact settings follow ``docs/design.md`` — ``ccd_tolerance`` ≤ 1e-8, ``solref = (2·dt, 1)``
(or the scene's ``contact_time_constant_s``),
``margin = gap = 0``, elliptic friction cones — with two changes measured here for *sliding*
with friction (see :data:`FRICTION_SOLREF`): the friction rows get their own slower
``solreffriction = (0.03, 1)`` and ``impratio = 100``, and ``solimp``'s dmin is 0.5. Without
them a peg sliding on the plate at μ = 0.4 chatters (contact lost and regained every few
steps), with or without the arm. Contacts are explicit pairs, so only the peg can touch the
plate; no geom takes part in dynamic collision detection. v0: one pair per (peg geom, plate
geom). v1: each disc pad has one or two pairs whose plate geom is the surface under it, chosen
every tick (:mod:`pih_gym.sim.pads`), so does each capsule of the edge break (two or four),
and the wall cylinder's pairs to far plate geoms are parked.

This module, :mod:`pih_gym.sim.pads` and :mod:`pih_gym.sim.plant` are the only code that
imports MuJoCo.
"""

from __future__ import annotations

import functools
import math

import mujoco
import numpy as np

from pih_gym.config import SceneConfig
from pih_gym.resources import asset_path
from pih_gym.sim.face import form_offsets_m, pad_impedance, pad_layout

#: Length by which the wall cylinder stops short of the bottom face [m].
CYLINDER_SHORTENING_M = 1e-4
#: z of the holder's end (where the peg starts) in the tool frame [m].
HOLDER_END_Z_M = 0.060
#: Density of the peg (aluminium) [kg/m³].
PEG_DENSITY_KG_M3 = 2700.0

#: The edge break's ring of capsules: how many, and their radius as a multiple of the break
#: (each capsule is tangent to the 45° cone at its mid-line; at 1 × e its lowest point stands
#: 0.29 e above the face and its outermost 0.21 e inside the wall).
EDGE_CAPSULES = 48
EDGE_CAPSULE_RADIUS_PER_BREAK = 1.0
#: A tiny plate geom far below the plate: where an unused pad contact pair points.
PAD_PARK_GEOM = "pad_park"

TOOL_BODY = "tool"
TIP_SITE = "tip"
SENSOR_SITE = "ft_sensor"
HOLE_SITE = "hole"
PLATE_BODY = "plate"
CAMERA = "closeup"


def contact_solref(scene: SceneConfig) -> list[float]:
    """Critically damped contact with the scene's ``contact_time_constant_s``; by default two
    physics steps, the stiffest contact MuJoCo resolves (``docs/design.md``)."""
    time_constant = scene.contact_time_constant_s
    return [2.0 * scene.timestep_s if time_constant is None else time_constant, 1.0]


#: Contact impedance. dmin 0.5 (the design notes' probe used 0.95) softens the first µm of
#: contact so that the friction-induced shift of the normal rows (below) does not lift the peg off.
CONTACT_SOLIMP = [0.5, 0.99, 0.0005, 0.5, 2.0]
#: Friction rows' own time constant and damping ratio. MuJoCo's friction rows carry a reference
#: velocity term ∝ 1/timeconst; at the elliptic cone's boundary the solver turns μ times it into
#: the normal row, which in steady sliding moves the normal spring's rest point outward by about
#: 2 μ |v_t| tc_n² / tc_f. With tc_f = tc_n = 1 ms that is ~8 µm at 10 mm/s against ~0.1 µm of
#: static penetration: the peg hovers, loses contact and slams back (normal force spikes of
#: thousands of N on a flat plate at μ = 0.4, even with no arm). tc_f = 30 ms keeps the shift
#: below the penetration while slip still stops in a few ms (a 1°-tilted peg still wedges).
FRICTION_SOLREF = [0.03, 1.0]
#: Ratio of frictional to normal constraint impedance; high so that sticking does not creep.
IMPRATIO = 100.0


def tip_offset_in_tool_m(scene: SceneConfig) -> float:
    """Distance from the sensor site (tool origin) to the peg tip along the tool z axis [m]."""
    return HOLDER_END_Z_M + scene.peg_length_m


def _set_contact(geom: mujoco.MjsGeom, scene: SceneConfig) -> None:
    """No dynamic collision detection: peg–plate contacts come from explicit pairs."""
    geom.contype = 0
    geom.conaffinity = 0
    geom.friction = [scene.friction, 0.005, 0.0001]
    geom.margin = 0.0
    geom.gap = 0.0


def _add_contact_pairs(spec: mujoco.MjSpec, scene: SceneConfig) -> None:
    """One explicit contact pair per (peg geom, plate geom): MuJoCo sets ``solreffriction``
    only on pairs. Only the peg can touch the plate; nothing else collides.

    With ``face_pads="disc"`` each face pad instead gets :func:`pad_slot_count` pairs whose
    plate geom is chosen each control tick (:mod:`pih_gym.sim.pads`): the plate surface under
    the pad, so a pad meets one surface once however the plate's boxes overlap."""
    peg = [g for g in spec.body(TOOL_BODY).geoms if g.name.startswith("peg_")]
    plate = [g for g in spec.body(PLATE_BODY).geoms if g.name != PAD_PARK_GEOM]
    disc = scene.face_pads == "disc"
    for g in peg:
        if disc and g.name.startswith(("peg_pad", "peg_edge")):
            slots = (pad_slot_count(scene) if g.name.startswith("peg_pad")
                     else edge_slot_count(scene))
            for k in range(slots):
                _add_pair(spec, scene, g.name, PAD_PARK_GEOM, f"{g.name}_s{k}")
            continue
        for h in plate:
            _add_pair(spec, scene, g.name, h.name)


def _add_pair(spec: mujoco.MjSpec, scene: SceneConfig, geom1: str, geom2: str,
              name: str = "") -> None:
    pair = spec.add_pair(geomname1=geom1, geomname2=geom2)
    if name:
        pair.name = name
    pair.condim = 3
    pair.friction = [scene.friction, scene.friction, 0.005, 0.0001, 0.0001]
    pair.solref = contact_solref(scene)
    pair.solimp = CONTACT_SOLIMP
    pair.solreffriction = FRICTION_SOLREF
    pair.margin = 0.0
    pair.gap = 0.0


def pad_slot_count(scene: SceneConfig) -> int:
    """Contact pairs per disc face pad: the rim (or frame) under it, and the hole's chamfer
    when there is one."""
    return 2 if (scene.with_hole and scene.chamfer_m > 0.0) else 1


def edge_slot_count(scene: SceneConfig) -> int:
    """Contact pairs per capsule of the peg's edge break: the rim (or frame) box under its
    middle and the neighbouring sector's rim box it may straddle, and the same two chamfer
    boxes when the hole has a chamfer."""
    return 4 if (scene.with_hole and scene.chamfer_m > 0.0) else 2


def configure_compiled(model: mujoco.MjModel, scene: SceneConfig) -> None:
    """Settings that need the compiled model: the rough-surface law of each disc pad's pairs
    (:func:`pih_gym.sim.face.pad_impedance`, whose stiffness depends on the contact row's
    inverse inertia ``Â``, the tool body's translational ``body_invweight0``), and the wrist
    gears' damping. A no-op for v0's scenes. Call once after compiling a scene or probe spec."""
    _configure_wrist_gears(model, scene)
    sigma = scene.contact_sigma_m
    if scene.face_pads != "disc" or sigma is None:
        return
    inverse_inertia = float(model.body_invweight0[model.body(TOOL_BODY).id, 0])
    _, areas = face_pad_layout(scene)
    elements = [(f"peg_pad{i}", float(a), pad_slot_count(scene)) for i, a in enumerate(areas)]
    if scene.peg_edge_break_m > 0.0:
        elements += [(f"peg_edge{j}", edge_capsule_area_m2(scene), edge_slot_count(scene))
                     for j in range(EDGE_CAPSULES)]
    for name, area, slots in elements:
        solref, solimp = pad_impedance(area, sigma, inverse_inertia)
        for k in range(slots):
            pair = model.pair(f"{name}_s{k}").id
            model.pair_solref[pair] = solref
            model.pair_solimp[pair] = solimp


#: Largest ω·dt of a gear mode the explicit spring is given (its stability limit is 2).
MAX_GEAR_MODE_STEP = 1.0


def gear_mode_rad_s(model: mujoco.MjModel) -> np.ndarray:
    """Each gear hinge's mode ω = √(K1 / I) [rad/s], I the inertia it carries at ``home``
    (the tool and peg about its axis: the diagonal of the joint-space inertia)."""
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    mujoco.mj_forward(model, data)
    inertia = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, inertia)
    dofs = [int(model.joint(name).dofadr[0]) for name in GEAR_JOINTS]
    return np.sqrt(model.jnt_stiffness[[model.joint(n).id for n in GEAR_JOINTS]]
                   / inertia[dofs, dofs])


def _configure_wrist_gears(model: mujoco.MjModel, scene: SceneConfig) -> None:
    """Damping ``2 ζ √(K1 I)`` on each gear hinge; refuses a mode too fast for the step."""
    if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, GEAR_JOINTS[0]) < 0:
        return  # no gears (rigid, or a probe scene)
    omega = gear_mode_rad_s(model)
    worst = float(omega.max() * model.opt.timestep)
    if worst > MAX_GEAR_MODE_STEP:
        raise ValueError(
            f"wrist_gear_stiffness_nm_rad={tuple(scene.wrist_gear_stiffness_nm_rad)!r}: the "
            f"gear modes at {np.round(omega).tolist()} rad/s give ω·dt = {worst:.2f} at "
            f"timestep_s={model.opt.timestep:g}, above {MAX_GEAR_MODE_STEP:g}; lower the "
            "stiffness or the timestep")
    for name, w in zip(GEAR_JOINTS, omega, strict=True):
        joint = model.joint(name)
        stiffness = float(model.jnt_stiffness[joint.id])
        model.dof_damping[joint.dofadr[0]] = 2.0 * scene.wrist_gear_damping_ratio * stiffness / w


def edge_capsule_area_m2(scene: SceneConfig) -> float:
    """The area [m²] of the 45° cone of the peg's edge break each capsule stands for."""
    e, r = scene.peg_edge_break_m, scene.peg_radius_m
    return 2.0 * math.pi * (r - 0.5 * e) * math.sqrt(2.0) * e / EDGE_CAPSULES


def face_pad_layout(scene: SceneConfig) -> tuple[np.ndarray, np.ndarray]:
    """The disc pads' centres (n, 2) [m] in the face plane and their areas [m²]."""
    return pad_layout(scene.face_radius_m, scene.pad_radius_m, scene.pad_spacing_m)


def face_pad_heights_m(scene: SceneConfig, depth_m: float) -> np.ndarray:
    """z [m] in the tool frame of each disc pad's centre for a face form of ``depth_m``:
    the pad's lowest point on the formed face (tool +z points out of the face)."""
    positions, _ = face_pad_layout(scene)
    offsets = form_offsets_m(positions, scene.face_radius_m, scene.face_form, depth_m)
    return tip_offset_in_tool_m(scene) - scene.pad_radius_m - offsets


def _add_peg(spec: mujoco.MjSpec, scene: SceneConfig) -> None:
    tool = spec.body(TOOL_BODY)
    _add_peg_geoms(tool, scene)
    r = scene.peg_radius_m
    length = scene.peg_length_m

    # The tool's explicit inertial (sensor + holder) gains the peg's mass.
    peg_mass = PEG_DENSITY_KG_M3 * math.pi * r * r * length
    peg_com = HOLDER_END_Z_M + 0.5 * length
    m0, c0 = tool.mass, float(tool.ipos[2])
    mass = m0 + peg_mass
    com = (m0 * c0 + peg_mass * peg_com) / mass
    i_peg_xx = peg_mass * (3 * r * r + length * length) / 12.0
    i_peg_zz = 0.5 * peg_mass * r * r
    ixx = (
        tool.inertia[0] + m0 * (c0 - com) ** 2 + i_peg_xx + peg_mass * (peg_com - com) ** 2
    )
    tool.mass = mass
    tool.ipos = [0.0, 0.0, com]
    tool.inertia = [ixx, ixx, tool.inertia[2] + i_peg_zz]


def _add_peg_geoms(tool: mujoco.MjsBody, scene: SceneConfig) -> None:
    """Wall cylinder, face pads and the tip site on ``tool`` (peg along the body's +z)."""
    r = scene.peg_radius_m
    length = scene.peg_length_m
    tip_z = tip_offset_in_tool_m(scene)
    shortening = max(CYLINDER_SHORTENING_M, scene.peg_edge_break_m)
    wall = tool.add_geom(
        name="peg_wall",
        type=mujoco.mjtGeom.mjGEOM_CYLINDER,
        size=[r, 0.5 * (length - shortening), 0.0],
        pos=[0.0, 0.0, HOLDER_END_Z_M + 0.5 * (length - shortening)],
        rgba=[0.85, 0.6, 0.2, 1.0],
    )
    _set_contact(wall, scene)

    rho = scene.pad_radius_m
    if scene.face_pads == "disc":
        positions, _ = face_pad_layout(scene)
        heights = face_pad_heights_m(scene, scene.face_form_depth_m)
        centres = [(x, y, z) for (x, y), z in zip(positions, heights, strict=True)]
    else:
        ring = r - rho
        centres = [(ring * math.cos(2.0 * math.pi * i / scene.pad_count),
                    ring * math.sin(2.0 * math.pi * i / scene.pad_count), tip_z - rho)
                   for i in range(scene.pad_count)]
    for i, centre in enumerate(centres):
        pad = tool.add_geom(
            name=f"peg_pad{i}",
            type=mujoco.mjtGeom.mjGEOM_SPHERE,
            size=[rho, 0.0, 0.0],
            pos=[float(v) for v in centre],
            rgba=[0.85, 0.5, 0.15, 1.0],
            group=3,
        )
        _set_contact(pad, scene)
    if scene.peg_edge_break_m > 0.0:
        _add_peg_edge_break(tool, scene)

    tool.add_site(name=TIP_SITE, pos=[0.0, 0.0, tip_z], size=[0.002, 0, 0])


def _add_peg_edge_break(tool: mujoco.MjsBody, scene: SceneConfig) -> None:
    """The peg's 45° edge break ``e`` between the face disc (radius r − e) and the wall
    cylinder (which starts e above the face): a closed ring of ``EDGE_CAPSULES`` capsules of
    radius ρ = ``EDGE_CAPSULE_RADIUS_PER_BREAK`` × e along the chords of a circle, each
    tangent to the cone at its mid-line (r − e/2, e/2 above the face). The ring has no gaps
    (neighbours share their end caps), its contacts are analytic and its normals smooth: a
    convex mesh frustum on the 45° chamfer gave one flat-on-flat patch whose contact points
    jumped (kN impacts at the drop, ``docs/fidelity/parts.md``, Changes). Each capsule carries
    the rough-surface law of its share of the cone's area (:func:`configure_compiled`)."""
    e, r = scene.peg_edge_break_m, scene.peg_radius_m
    rho = EDGE_CAPSULE_RADIUS_PER_BREAK * e
    ring = r - 0.5 * e - rho / math.sqrt(2.0)  # the capsules' axis circle
    z = tip_offset_in_tool_m(scene) - 0.5 * e - rho / math.sqrt(2.0)
    n = EDGE_CAPSULES
    half_chord = ring * math.sin(math.pi / n)
    for j in range(n):
        mid = 2.0 * math.pi * (j + 0.5) / n
        centre = ring * math.cos(math.pi / n)
        # the capsule's axis (its z) along the chord: a turn about x takes z to y, one about
        # the tool's z by ``mid`` takes y to the tangent (−sin, cos, 0)
        about_z = np.array([math.cos(0.5 * mid), 0.0, 0.0, math.sin(0.5 * mid)])
        about_x = np.array([math.cos(-math.pi / 4.0), math.sin(-math.pi / 4.0), 0.0, 0.0])
        quat = np.zeros(4)
        mujoco.mju_mulQuat(quat, about_z, about_x)
        capsule = tool.add_geom(
            name=f"peg_edge{j}",
            type=mujoco.mjtGeom.mjGEOM_CAPSULE,
            size=[rho, half_chord, 0.0],
            pos=[centre * math.cos(mid), centre * math.sin(mid), z],
            quat=[float(v) for v in quat],
            rgba=[0.85, 0.6, 0.2, 1.0],
        )
        _set_contact(capsule, scene)


#: The joints ``SceneConfig.wrist_joint_friction_nm`` sets (``assets/arm.xml``'s names).
WRIST_JOINTS = ("joint4", "joint5", "joint6")


def build_robot_spec(scene: SceneConfig) -> mujoco.MjSpec:
    """The arm with its sensor, tool and the configured peg; no environment.

    Its XML (``spec.to_xml()``) is what the controller's Pinocchio model is built from, so the
    simulator and the controller share one description of the robot.
    """
    spec = mujoco.MjSpec.from_file(str(asset_path("arm.xml")))
    if scene.wrist_joint_friction_nm is not None:
        for name, friction in zip(WRIST_JOINTS, scene.wrist_joint_friction_nm, strict=True):
            spec.joint(name).frictionloss = float(friction)
    _add_peg(spec, scene)
    return spec


#: The gear hinges ``SceneConfig.wrist_gear_stiffness_nm_rad`` adds (joints 4 and 5's gears).
GEAR_JOINTS = ("gear4", "gear5")


@functools.lru_cache(maxsize=1)
def wrist_gear_frames() -> tuple[tuple[tuple[float, ...], tuple[float, ...]], ...]:
    """Each gear hinge's anchor and axis in the tool frame [m, unit vector]: the wrist centre
    (joint 5's anchor, where the spherical wrist's axes meet) and joint 4's and joint 5's axes
    at ``home``, from ``assets/arm.xml``."""
    model = mujoco.MjSpec.from_file(str(asset_path("arm.xml"))).compile()
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    mujoco.mj_kinematics(model, data)
    tool = model.body(TOOL_BODY).id
    rotation = data.xmat[tool].reshape(3, 3)
    centre = rotation.T @ (data.xanchor[model.joint("joint5").id] - data.xpos[tool])
    return tuple((tuple(float(v) for v in centre),
                  tuple(float(v) for v in rotation.T @ data.xaxis[model.joint(name).id]))
                 for name in WRIST_JOINTS[:2])


def _add_wrist_gears(spec: mujoco.MjSpec, scene: SceneConfig) -> None:
    """The gears of joints 4 and 5 as springs at the wrist centre between link 6 and the tool
    (their damping and slip are set on the compiled model); the ``home`` key keeps them
    untwisted."""
    if scene.wrist_gear_stiffness_nm_rad is None:
        return
    tool = spec.body(TOOL_BODY)
    for name, (anchor, axis), stiffness in zip(GEAR_JOINTS, wrist_gear_frames(),
                                               scene.wrist_gear_stiffness_nm_rad, strict=True):
        tool.add_joint(name=name, type=mujoco.mjtJoint.mjJNT_HINGE, pos=list(anchor),
                       axis=list(axis), stiffness=float(stiffness))
    for key in spec.keys:
        key.qpos = list(key.qpos) + [0.0] * len(GEAR_JOINTS)


def _plate_geom(
    plate: mujoco.MjsBody,
    scene: SceneConfig,
    name: str,
    half_size: tuple[float, float, float],
    pos: tuple[float, float, float],
    yaw: float = 0.0,
    pitch: float = 0.0,
) -> None:
    quat = np.zeros(4)
    mujoco.mju_euler2Quat(quat, np.array([yaw, pitch, 0.0]), "zyx")
    geom = plate.add_geom(
        name=name,
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=list(half_size),
        pos=list(pos),
        quat=list(quat),
        rgba=[0.55, 0.62, 0.7, 1.0],
    )
    _set_contact(geom, scene)


def _ring(
    plate: mujoco.MjsBody,
    scene: SceneConfig,
    prefix: str,
    inner_radius: float,
    outer_radius: float,
    z_top: float,
    z_bottom: float,
) -> None:
    """Boxes whose inner faces are tangent to ``inner_radius`` between two heights."""
    n = scene.hole_segments
    depth = outer_radius - inner_radius
    half_width = outer_radius * math.tan(math.pi / n) + 1e-4
    for i in range(n):
        yaw = 2.0 * math.pi * i / n
        centre = inner_radius + 0.5 * depth
        _plate_geom(
            plate,
            scene,
            f"{prefix}{i}",
            (0.5 * depth, half_width, 0.5 * (z_top - z_bottom)),
            (centre * math.cos(yaw), centre * math.sin(yaw), 0.5 * (z_top + z_bottom)),
            yaw=yaw,
        )


def frame_opening_half_m(scene: SceneConfig) -> float:
    """Half-size [m] of the square opening of the plate's outer frame: the hole's opening
    (R + chamfer) plus 5 mm."""
    return scene.hole_radius_m + scene.chamfer_m + 0.005


def _add_plate(spec: mujoco.MjSpec, scene: SceneConfig) -> None:
    tilt_quat = np.zeros(4)
    mujoco.mju_euler2Quat(
        tilt_quat, np.array([scene.hole_tilt_rad[0], scene.hole_tilt_rad[1], 0.0]), "xyz"
    )
    plate = spec.worldbody.add_body(
        name=PLATE_BODY, pos=list(scene.true_hole_position_m), quat=list(tilt_quat)
    )
    plate.add_site(name=HOLE_SITE, size=[0.002, 0, 0], rgba=[0.1, 0.8, 0.1, 1])
    h = scene.plate_half_size_m
    depth = scene.hole_depth_m
    if scene.face_pads == "disc":
        _plate_geom(plate, scene, PAD_PARK_GEOM, (1e-4, 1e-4, 1e-4), (0.0, 0.0, -1.0))
    if not scene.with_hole:
        _plate_geom(plate, scene, "plate_top", (h, h, 0.5 * depth), (0.0, 0.0, -0.5 * depth))
        return

    radius = scene.hole_radius_m
    c = scene.chamfer_m
    frame_inner = frame_opening_half_m(scene)
    ring_outer = frame_inner * math.sqrt(2.0) + 0.002
    _ring(plate, scene, "hole_wall", radius, ring_outer, -c, -depth)
    if c > 0.0:
        _ring(plate, scene, "hole_rim", radius + c, ring_outer, 0.0, -c)
        n = scene.hole_segments
        thickness = 0.5 * c
        half_slope = 0.5 * c * math.sqrt(2.0)
        half_width = (radius + c) * math.tan(math.pi / n) + 1e-4
        for i in range(n):
            yaw = 2.0 * math.pi * i / n
            # Face centre at (R + c/2, -c/2); the box lies behind the 45° face.
            face_r, face_z = radius + 0.5 * c, -0.5 * c
            back = 0.5 * thickness / math.sqrt(2.0)
            centre_r, centre_z = face_r + back, face_z - back
            _plate_geom(
                plate,
                scene,
                f"hole_chamfer{i}",
                (half_slope, half_width, 0.5 * thickness),
                (centre_r * math.cos(yaw), centre_r * math.sin(yaw), centre_z),
                yaw=yaw,
                pitch=-math.pi / 4.0,
            )
    # Square frame around the ring (four boxes) and the hole's bottom slab.
    a = frame_inner
    half_z = 0.5 * depth
    _plate_geom(plate, scene, "frame_px", (0.5 * (h - a), h, half_z), (0.5 * (h + a), 0, -half_z))
    _plate_geom(
        plate, scene, "frame_nx", (0.5 * (h - a), h, half_z), (-0.5 * (h + a), 0, -half_z)
    )
    _plate_geom(plate, scene, "frame_py", (a, 0.5 * (h - a), half_z), (0, 0.5 * (h + a), -half_z))
    _plate_geom(
        plate, scene, "frame_ny", (a, 0.5 * (h - a), half_z), (0, -0.5 * (h + a), -half_z)
    )
    _plate_geom(plate, scene, "hole_bottom", (h, h, 0.005), (0.0, 0.0, -depth - 0.005))


def _set_options(spec: mujoco.MjSpec, scene: SceneConfig) -> None:
    opt = spec.option
    opt.timestep = scene.timestep_s
    opt.ccd_tolerance = scene.ccd_tolerance
    opt.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    opt.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    opt.impratio = IMPRATIO


def build_probe_spec(scene: SceneConfig, mass_kg: float = 0.5, tilt: bool = False,
                     inertia_kg_m2: float = 1e-4) -> mujoco.MjSpec:
    """The peg alone on x, y, z slide joints above the plate: a probe of the contact model
    without the arm or the controller (the contact study of ``docs/design.md``). With ``tilt``,
    two hinges about the body's x and y axes through the tip (the face centre) let it tilt.

    The probe body (``tool``) has its peg axis along world −z, like the arm's tool at ``home``,
    and starts with the tip 1 mm above the nominal hole. Push it with ``xfrc_applied``.
    Compile it, then :func:`configure_compiled`.
    """
    spec = mujoco.MjSpec()
    spec.modelname = "pih_probe"
    _set_options(spec, scene)
    hx, hy, hz = scene.nominal_hole_position_m
    tip_z = tip_offset_in_tool_m(scene)
    probe = spec.worldbody.add_body(name=TOOL_BODY, pos=[hx, hy, hz + 0.001 + tip_z],
                                    quat=[0.0, 1.0, 0.0, 0.0])  # body +z points down
    for axis, name in (([1, 0, 0], "slide_x"), ([0, 1, 0], "slide_y"), ([0, 0, 1], "slide_z")):
        probe.add_joint(name=name, type=mujoco.mjtJoint.mjJNT_SLIDE, axis=axis)
    if tilt:
        for axis, name in (([1, 0, 0], "tilt_x"), ([0, 1, 0], "tilt_y")):
            probe.add_joint(name=name, type=mujoco.mjtJoint.mjJNT_HINGE, axis=axis,
                            pos=[0.0, 0.0, tip_z])
    probe.mass = mass_kg
    probe.ipos = [0.0, 0.0, 0.5 * tip_z]
    probe.inertia = [inertia_kg_m2] * 3
    probe.explicitinertial = True
    _add_peg_geoms(probe, scene)
    _add_plate(spec, scene)
    _add_contact_pairs(spec, scene)
    return spec


def build_scene_spec(scene: SceneConfig) -> mujoco.MjSpec:
    """The full scene: robot, plate with hole, table, light and a close-up camera."""
    spec = build_robot_spec(scene)
    spec.modelname = "pih_scene"
    _add_wrist_gears(spec, scene)
    _set_options(spec, scene)
    world = spec.worldbody
    hx, hy, hz = scene.nominal_hole_position_m
    table_top = hz - scene.hole_depth_m - 0.01
    table = world.add_geom(
        name="table",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[0.3, 0.3, 0.5 * table_top],
        pos=[hx, hy, 0.5 * table_top],
        rgba=[0.35, 0.3, 0.25, 1.0],
    )
    table.contype = 0
    table.conaffinity = 0
    world.add_light(pos=[hx, hy - 0.6, hz + 1.0], dir=[0, 0.5, -1.0])
    world.add_light(pos=[hx + 0.6, hy + 0.3, hz + 0.8], dir=[-0.5, -0.3, -1.0])
    target = np.array([hx, hy, hz + 0.01])
    eye = target + np.array([0.05, -0.16, 0.06])
    forward = target - eye
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    mat = np.column_stack([right, up, -forward])
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, mat.flatten())
    world.add_camera(name=CAMERA, pos=list(eye), quat=list(quat), fovy=45.0)
    _add_plate(spec, scene)
    _add_contact_pairs(spec, scene)
    return spec
