"""The machined parts of the v1 env against their sources and hand calculations
(``docs/fidelity/parts.md`` [T1]–[T3]): the rough-surface law, the press per finish, the
centre of pressure of a pressed crescent, the effect of form, edge breaks and misalignment on
the contact moment, the validation of each field, the pads' pairing with the plate, and v0 bit
for bit."""

from __future__ import annotations

import math
import pickle
import subprocess
import sys
from dataclasses import replace

import mujoco
import numpy as np
import pytest

from pih_gym.config import SceneConfig
from pih_gym.envs.registry import MACHINED_PARTS, env_config
from pih_gym.sim.face import (
    EXPONENTIAL_RANGE_SIGMAS,
    FINISHES,
    combined_roughness_m,
    pad_force_n,
)
from pih_gym.sim.pads import PadSlots
from pih_gym.sim.scene import (
    TIP_SITE,
    TOOL_BODY,
    build_probe_spec,
    configure_compiled,
    face_pad_layout,
)

#: A probe body whose contact rows have the arm tool's inverse inertia (Â ≈ 0.148 / kg), so
#: the pads' reference dynamics are the arm's.
PROBE_MASS_KG = 6.75
PRESS_N = 10.0


def _machined(peg_mm: int = 20, **changes) -> SceneConfig:
    """The v1 scene of a peg (its registered parts), with changes."""
    scene = env_config(f"pih_gym/PegInHole{'' if peg_mm == 20 else '30'}-v1").scene
    return replace(scene, **changes)


class Probe:
    """The peg alone on slides (and tilt hinges through the tip with ``tilt``) over the
    plate, gravity off, pushed down with a constant force at the tip."""

    def __init__(self, scene: SceneConfig, tilt: bool = False, hold_xy: bool = True) -> None:
        spec = build_probe_spec(scene, mass_kg=PROBE_MASS_KG, tilt=tilt, inertia_kg_m2=1e-3)
        self.model = mujoco.MjModel.from_xml_string(spec.to_xml())
        configure_compiled(self.model, scene)
        self.model.opt.gravity[:] = 0.0
        self.data = mujoco.MjData(self.model)
        self.slots = PadSlots(self.model, self.data, scene)
        self.scene, self.hold_xy = scene, hold_xy
        self.body = self.model.body(TOOL_BODY).id
        self.tip = self.model.site(TIP_SITE).id
        mujoco.mj_forward(self.model, self.data)

    def press(self, force_n: float, torque_nm=(0.0, 0.0), seconds: float = 0.5) -> None:
        m, d = self.model, self.data
        for _ in range(round(seconds / m.opt.timestep)):
            tip = d.site_xpos[self.tip]
            f = np.array([0.0, 0.0, -force_n])
            d.xfrc_applied[self.body, :3] = f
            d.xfrc_applied[self.body, 3:] = (np.array([*torque_nm, 0.0])
                                             + np.cross(tip - d.xipos[self.body], f))
            if self.hold_xy:
                d.qpos[:2] = 0.0
                d.qvel[:2] = 0.0
            self.slots.update()
            mujoco.mj_step(m, d)

    def tip_height_m(self) -> float:
        return float(self.data.site_xpos[self.tip][2])

    def tilt_x_rad(self) -> float:
        return float(self.data.qpos[3])

    def pressure_centre_m(self) -> np.ndarray:
        """Centre of the contacts' normal forces relative to the tip, world x, y [m]."""
        m, d = self.model, self.data
        f6 = np.zeros(6)
        total, moment = 0.0, np.zeros(2)
        for i in range(d.ncon):
            con = d.contact[i]
            mujoco.mj_contactForce(m, d, i, f6)
            fz = abs((con.frame.reshape(3, 3).T @ f6[:3])[2])
            total += fz
            moment += fz * (con.pos[:2] - d.site_xpos[self.tip][:2])
        return moment / total


def _flat_plate(peg_mm: int = 20, **changes) -> SceneConfig:
    return _machined(peg_mm, **{"with_hole": False, "face_form": "flat", "peg_edge_break_m": 0.0,
                                "chamfer_m": 0.0, "friction": 0.0, **changes})


# ----------------------------------------------------------------------------- the law
def test_the_pad_law_is_exponential_with_scale_sigma_over_its_range():
    """d ln f / d r = 1/σ within 4.2 % over 1.5–8 σ (the fitted impedance)."""
    sigma = 2e-6
    lo, hi = EXPONENTIAL_RANGE_SIGMAS
    r = np.linspace(lo, hi, 400) * sigma
    slope = np.gradient(np.log(pad_force_n(r, 1e-6, sigma)), r) * sigma
    assert np.all(np.abs(slope - 1.0) < 0.042), slope.min()
    # beyond the range it is not (the test can fail): well below 1.5 σ the slope is steeper
    assert np.gradient(np.log(pad_force_n(np.array([0.3, 0.31]) * sigma, 1e-6, sigma)),
                       sigma * 0.01)[0] * sigma > 1.5


def test_combined_roughness_is_the_rq_sum_of_the_two_finishes():
    assert combined_roughness_m("turned", "ground") == pytest.approx(
        math.sqrt(math.pi / 2) * math.hypot(1.6e-6, 0.4e-6))
    assert _machined().contact_sigma_m == pytest.approx(2.067e-6, rel=1e-3)


# ----------------------------------------------------------------------------- [T2] press
@pytest.mark.parametrize("finish", FINISHES)
def test_press_per_finish_normal_and_rotational_stiffness(finish):
    """A flat face pressed on a flat plate at 10 N: normal stiffness P/σ (its even deflection
    load/stiffness = σ) within 10 %, rotational stiffness P r_f²/(4σ) within 15 % (σ of the
    finish on the ground plate)."""
    scene = _flat_plate(face_finish=finish)
    sigma = combined_roughness_m(finish, "ground")
    probe = Probe(scene, tilt=True)
    probe.press(PRESS_N, seconds=0.6)
    z10 = probe.tip_height_m()
    probe.press(PRESS_N + 1.0, seconds=0.3)
    k_normal = 1.0 / (z10 - probe.tip_height_m())
    assert k_normal == pytest.approx(PRESS_N / sigma, rel=0.10)
    assert PRESS_N / k_normal == pytest.approx(sigma, rel=0.10)  # the even deflection
    probe.press(PRESS_N, torque_nm=(2e-3, 0.0), seconds=0.6)
    up = probe.tilt_x_rad()
    probe.press(PRESS_N, torque_nm=(-2e-3, 0.0), seconds=0.6)
    k_rot = 4e-3 / abs(up - probe.tilt_x_rad())
    assert k_rot == pytest.approx(PRESS_N * scene.face_radius_m**2 / 4 / sigma, rel=0.15)


def test_smoother_finishes_are_stiffer_in_proportion_to_one_over_sigma():
    stiffness = {}
    for finish in ("lapped", "milled"):
        probe = Probe(_flat_plate(face_finish=finish))
        probe.press(PRESS_N, seconds=0.5)
        z = probe.tip_height_m()
        probe.press(PRESS_N + 1.0, seconds=0.3)
        stiffness[finish] = 1.0 / (z - probe.tip_height_m())
    expected = combined_roughness_m("milled", "ground") / combined_roughness_m("lapped", "ground")
    assert stiffness["lapped"] / stiffness["milled"] == pytest.approx(expected, rel=0.05)


# ----------------------------------------------------------------------------- [T1] centroid
def _crescent_centroid(face_radius, hole_radius, hole_offset, n=900):
    xs = np.linspace(-face_radius, face_radius, n)
    x, y = np.meshgrid(xs, xs)
    inside = (x**2 + y**2 <= face_radius**2) & (
        (x - hole_offset[0]) ** 2 + (y - hole_offset[1]) ** 2 >= hole_radius**2)
    return np.array([x[inside].mean(), y[inside].mean()])


def pressed_crescents(peg_mm: int, distance_mm: float, **changes):
    """[T1]'s presses: a flat, parallel face pressed at 10 N with the hole ``distance_mm`` off in
    8 directions; yields (direction index, centre of pressure, the crescent's centroid) [m].
    ``changes`` go to the scene (``docs/benchmark_versions/pad_spacing.py`` varies the pads)."""
    for k in range(8):
        angle = 2.0 * math.pi * k / 8
        offset = (1e-3 * distance_mm * math.cos(angle), 1e-3 * distance_mm * math.sin(angle))
        scene = _machined(peg_mm, face_form="flat", friction=0.0, hole_offset_m=offset, **changes)
        probe = Probe(scene)
        probe.press(PRESS_N, seconds=0.4)
        centroid = _crescent_centroid(scene.face_radius_m, scene.hole_radius_m + scene.chamfer_m,
                                      offset)
        yield k, probe.pressure_centre_m(), centroid


@pytest.mark.parametrize("peg_mm", [20, 30])
@pytest.mark.parametrize("distance_mm", [5.0, 5.0 * math.sqrt(2.0)])
def test_pressed_crescent_has_its_centre_of_pressure_at_its_centroid(peg_mm, distance_mm):
    """[T1] A flat, parallel face pressed on the plate with the hole 5 or 7.07 mm off in 8
    directions: the centre of pressure is the crescent's centroid (face disc r − e minus the
    hole's opening R + c) within 5 % of its distance from the tip."""
    for k, centre, centroid in pressed_crescents(peg_mm, distance_mm):
        error = np.linalg.norm(centre - centroid)
        assert error <= 0.05 * np.linalg.norm(centroid), (k, centre, centroid)


# ----------------------------------------------------------------------------- [T3] fields
def _crescent_moment(edge_break_m: float, chamfer_m: float, offset) -> tuple[float, float]:
    """The measured and the hand moment [N·m] about the tip of a 10 N press: P × the
    centroid of the face disc r − e outside the opening R + c."""
    scene = _machined(face_form="flat", friction=0.0, hole_offset_m=offset,
                      peg_edge_break_m=edge_break_m, chamfer_m=chamfer_m)
    probe = Probe(scene)
    probe.press(PRESS_N, seconds=0.4)
    hand = _crescent_centroid(scene.face_radius_m, scene.hole_radius_m + chamfer_m, offset)[0]
    return PRESS_N * probe.pressure_centre_m()[0], PRESS_N * hand


@pytest.mark.parametrize("edge_break_m, chamfer_m", [(0.0, 1e-3), (2e-4, 2e-4)])
def test_edge_breaks_move_the_pressed_crescents_moment_as_the_hand_calculation(
        edge_break_m, chamfer_m):
    """The moment of a 10 N press about the tip, hole 5 mm off: with v1's 0.2 mm breaks the
    hand calculation's within 5 % ([T1]); a 1 mm hole chamfer (a change well above the pads'
    discretisation error) changes it from the sharp hole's by the hand calculation's change
    within 30 % of that change. (A peg edge break barely moves a crescent's centroid: its
    effect is on the pivot, the next test.)"""
    offset = (-5e-3, 0.0)
    measured, hand = _crescent_moment(edge_break_m, chamfer_m, offset)
    if edge_break_m < 1e-3 and chamfer_m < 1e-3:  # v1's breaks: [T1]'s bound
        assert measured == pytest.approx(hand, rel=0.05)
    else:
        sharp_measured, sharp_hand = _crescent_moment(0.0, 0.0, offset)
        assert abs(hand - sharp_hand) > 0.03 * abs(sharp_hand)
        assert measured - sharp_measured == pytest.approx(hand - sharp_hand,
                                                          rel=0.3), (measured, sharp_measured)


@pytest.mark.parametrize("edge_break_m", [0.0, 1e-3])
def test_a_pressed_face_tips_at_the_moment_its_edge_break_leaves(edge_break_m):
    """A face pressed flat at 10 N tips over its edge once the moment exceeds P (r − e − ρ),
    the lever of its outermost pads: 0.95 of it holds (tilt < 6 mrad: the rough contact
    softens as the far side unloads), 1.05 of it tips (> 15 mrad). A sharp face's lever is
    1 mm longer than a 1 mm break's, 11 % of it."""
    scene = _flat_plate(peg_edge_break_m=edge_break_m)
    lever = scene.peg_radius_m - edge_break_m - scene.pad_radius_m
    for fraction, tips in ((0.95, False), (1.05, True)):
        probe = Probe(scene, tilt=True)
        probe.press(PRESS_N, seconds=0.2)
        probe.press(PRESS_N, torque_nm=(fraction * PRESS_N * lever, 0.0), seconds=0.4)
        assert (abs(probe.tilt_x_rad()) > 1.5e-2) == tips, (fraction, probe.tilt_x_rad())
        if not tips:
            assert abs(probe.tilt_x_rad()) < 6e-3


def _law_weighted_mean(positions, areas, sigma, penetration_offsets, coordinate):
    """The force-weighted mean of ``coordinate`` over pads whose penetrations differ by
    ``penetration_offsets`` from a common one, under the exponential law."""
    weights = areas * np.exp(penetration_offsets / sigma)
    return float(np.sum(weights * coordinate) / np.sum(weights))


@pytest.mark.parametrize("tilt_rad", [5e-4, 1e-3])
def test_misalignment_shifts_the_centre_of_pressure_as_the_exponential_law_says(tilt_rad):
    """A face held parallel to world, pressed at 10 N on a plate tilted by θ about x: pad i's
    penetration is larger by θ y_i, so the centre of pressure is Σ A e^{θ y/σ} y / Σ A e^{θ y/σ}
    (the contact moment P ȳ), within 5 %."""
    scene = _flat_plate(hole_tilt_rad=(tilt_rad, 0.0))
    probe = Probe(scene)
    probe.press(PRESS_N, seconds=0.5)
    positions, areas = face_pad_layout(scene)
    y = positions[:, 1]
    hand = _law_weighted_mean(positions, areas, scene.contact_sigma_m, tilt_rad * y, y)
    measured = probe.pressure_centre_m()[1]
    assert measured == pytest.approx(hand, rel=0.05)
    assert abs(hand) > 0.1 * scene.face_radius_m  # a real shift, not noise


@pytest.mark.parametrize("form, sign", [("dish", 1.0), ("dome", -1.0)])
def test_a_dish_loads_the_rim_and_a_dome_the_centre_as_the_law_says(form, sign):
    """A dish of depth h raises the rim pads' penetration by h (1 − ρ²/r_f²) relative to the
    centre's; pressed flat, the rotational stiffness is P ⟨x²⟩_f / σ with the force-weighted
    ⟨x²⟩ of the law: higher for a dish, lower for a dome, within 15 %."""
    depth = 2e-6
    scene = _flat_plate(face_form=form, face_form_depth_m=depth)
    probe = Probe(scene, tilt=True)
    probe.press(PRESS_N, seconds=0.6)
    probe.press(PRESS_N, torque_nm=(2e-3, 0.0), seconds=0.6)
    up = probe.tilt_x_rad()
    probe.press(PRESS_N, torque_nm=(-2e-3, 0.0), seconds=0.6)
    k_rot = 4e-3 / abs(up - probe.tilt_x_rad())
    positions, areas = face_pad_layout(scene)
    rho2 = np.sum(positions**2, axis=1) / scene.face_radius_m**2
    offsets = sign * depth * (rho2 - 1.0)  # the rim's penetration relative to the centre's
    x = positions[:, 0]
    hand = PRESS_N * _law_weighted_mean(positions, areas, scene.contact_sigma_m, offsets,
                                        x**2) / scene.contact_sigma_m
    flat = PRESS_N * np.sum(areas * x**2) / np.sum(areas) / scene.contact_sigma_m
    assert k_rot == pytest.approx(hand, rel=0.15)
    assert sign * (hand - flat) > 0.1 * flat  # a real effect
    assert sign * (k_rot - flat) > 0.5 * sign * (hand - flat)  # seen in the simulation too


@pytest.mark.parametrize("changes, name", [
    ({"face_form": "dish", "face_form_depth_m": -1e-6}, "face_form_depth_m"),
    ({"face_form": "dome", "face_form_depth_m": 1e-3}, "face_form_depth_m"),
    ({"hole_tilt_rad": (1.0, 0.0)}, "hole_tilt_rad"),
    ({"face_finish": "polished"}, "face_finish"),
    ({"plate_finish": "sandblasted"}, "plate_finish"),
    ({"face_pads": "grid"}, "face_pads"),
    ({"peg_edge_break_m": -1e-4}, "peg_edge_break_m"),
    ({"contact_roughness_m": -1e-6, "face_finish": None, "plate_finish": None},
     "contact_roughness_m"),
    ({"face_pads": "ring"}, "face_pads"),  # a rough contact needs the disc
    ({"wrist_joint_friction_nm": (0.3, -0.1, 0.3)}, "wrist_joint_friction_nm"),
    ({"wrist_joint_friction_nm": (0.3, 0.3)}, "wrist_joint_friction_nm"),
    ({"wrist_joint_friction_nm": (0.3, 0.3, 7.4)}, "wrist_joint_friction_nm"),  # joint 6's limit
])
def test_bad_machined_fields_are_refused_by_name(changes, name):
    with pytest.raises(ValueError, match=name):
        _machined(**changes)


def test_wrist_friction_sets_the_three_wrist_joints_and_nothing_else():
    from pih_gym.sim.scene import build_robot_spec

    default = build_robot_spec(_machined()).compile()
    rubbing = build_robot_spec(_machined(wrist_joint_friction_nm=(0.3, 1.0, 3.3))).compile()
    np.testing.assert_array_equal(default.dof_frictionloss, [0.05] * 6)
    np.testing.assert_array_equal(rubbing.dof_frictionloss, [0.05, 0.05, 0.05, 0.3, 1.0, 3.3])
    for name in ("dof_armature", "dof_damping", "body_mass", "jnt_range", "geom_size"):
        np.testing.assert_array_equal(getattr(rubbing, name), getattr(default, name), name)


@pytest.mark.parametrize("ratio", [0.5, 2.0])
def test_wrist_friction_is_a_joint_side_coulomb_torque(ratio):
    """Hand calculation, joint 6 alone (gravity off, the other joints locked by their friction
    being far above any load): a torque τ on the joint holds it still below the friction f and
    accelerates it at (τ − f) / (I_link + armature) above, I the joint's own inertia."""
    from pih_gym.sim.scene import build_robot_spec

    friction = 1.0
    model = build_robot_spec(_machined(wrist_joint_friction_nm=(friction,) * 3)).compile()
    model.opt.gravity[:] = 0.0
    model.dof_frictionloss[:5] = 1e3
    model.dof_damping[:] = 0.0
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    mass = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, mass)
    inertia = mass[5, 5]  # armature included
    data.qfrc_applied[5] = ratio * friction
    seconds = 0.2
    for _ in range(round(seconds / model.opt.timestep)):
        mujoco.mj_step(model, data)
    if ratio < 1.0:
        assert abs(data.qvel[5]) < 1e-3 * friction / inertia  # stuck (soft-constraint creep)
    else:
        expected = (ratio - 1.0) * friction / inertia * seconds
        assert data.qvel[5] == pytest.approx(expected, rel=0.1)
    assert np.abs(data.qvel[:5]).max() < 1e-3  # the other joints held


def test_misalignment_and_form_draws_are_validated_by_name():
    with pytest.raises(ValueError, match="hole_tilt_std_rad"):
        env_config("pih_gym/PegInHole-v1", {"hole_tilt_std_rad": 1.0})
    with pytest.raises(ValueError, match="face_form_depth_range_m"):
        env_config("pih_gym/PegInHole-v1", {"face_form_depth_range_m": (0.0, 1e-3)})
    with pytest.raises(ValueError, match="face_form_depth_range_m"):
        env_config("pih_gym/PegInHole-v0", {"face_form_depth_range_m": (0.0, 1e-6)})


# ----------------------------------------------------------------------------- the pairs
def test_every_pad_meets_the_plate_box_it_stands_over():
    """Wherever the face is, each pad's first slot is a plate box whose top-face footprint
    contains the pad's centre (so it meets the surface under it), and with a chamfer its second
    slot is the chamfer box of the same sector."""
    scene = _machined(face_form="flat")
    probe = Probe(scene, hold_xy=False)
    probe.slots.cull = False  # the choice of box, not the parking
    m, d = probe.model, probe.data
    rng = np.random.default_rng(0)
    plate = m.body("plate").id
    for _ in range(40):
        d.qpos[:2] = rng.uniform(-0.009, 0.009, 2)
        mujoco.mj_kinematics(m, d)
        probe.slots.update()
        for g in probe.slots.pad_geoms:
            first = m.pair(f"{m.geom(g).name}_s0").id
            box = int(m.pair_geom2[first])
            name = m.geom(box).name
            assert m.geom_bodyid[box] == plate
            over = d.geom_xpos[g] - d.xpos[plate]  # the plate frame is world-aligned here
            angle = math.atan2(over[1], over[0])
            sector = round(angle * 16 / (2 * math.pi)) % 16
            radial = np.hypot(over[0], over[1]) * math.cos(angle - 2 * math.pi * sector / 16)
            if radial >= scene.hole_radius_m + scene.chamfer_m:  # outside the 16-gon opening
                local = d.geom_xmat[box].reshape(3, 3).T @ (d.geom_xpos[g] - d.geom_xpos[box])
                half = m.geom_size[box]
                assert abs(local[0]) <= half[0] + 1e-9 and abs(local[1]) <= half[1] + 1e-9, (
                    m.geom(g).name, name)
            else:  # over the opening: the rim box of its sector, whose edge it may meet
                assert name == f"hole_rim{sector}"
            second = m.geom(int(m.pair_geom2[m.pair(f"{m.geom(g).name}_s1").id])).name
            if name.startswith("hole_rim"):
                assert second == "hole_chamfer" + name.removeprefix("hole_rim")
            else:
                assert second == "pad_park"


def _v1_episode_digest(env_id: str, cull: bool, offset, seconds: float = 3.0,
                      seed: int = 3, policy_name: str = "analytic") -> tuple[str, int]:
    """The digest of a v1 episode, and how many pairs pointed at the parked geom at the agent
    steps' ends, summed."""
    import hashlib

    import gymnasium as gym

    from pih_gym.policies import baseline_policy
    from pih_gym.sim.scene import PAD_PARK_GEOM

    env = gym.make(env_id, max_episode_s=seconds)
    policy = baseline_policy("analytic", env.unwrapped.config)
    rng = np.random.default_rng(seed)
    obs, _ = env.reset(seed=seed, options={"hole_offset": offset})
    plant = env.unwrapped.loop.plant
    plant._pad_slots.cull = cull
    park = plant.model.geom(PAD_PARK_GEOM).id
    digest = hashlib.sha256(obs.tobytes())
    parked = 0
    while True:
        action = (policy.predict(obs, deterministic=True)[0] if policy_name == "analytic"
                  else rng.uniform(-1, 1, env.action_space.shape).astype(np.float32))
        obs, _, terminated, truncated, info = env.step(action)
        digest.update(obs.tobytes())
        digest.update(np.float64(info["max_force_n"]).tobytes())
        parked += int(np.sum(plant.model.pair_geom2 == park))
        if terminated or truncated:
            return digest.hexdigest(), parked


@pytest.mark.slow
@pytest.mark.parametrize("env_id, offset, seconds, seed, policy_name", [
    ("pih_gym/PegInHole-v1", (-5e-3, -5e-3), 3.0, 3, "analytic"),
    ("pih_gym/PegInHole-v1", (5e-3, 0.0), 3.0, 3, "analytic"),
    ("pih_gym/PegInHole-v1", (-5e-3, 0.0), 6.0, 1982462498, "analytic"),
    ("pih_gym/PegInHole30-v1", (5e-3, 0.0), 3.0, 3, "analytic"),
    ("pih_gym/PegInHole-v1", (0.0, 5e-3), 3.0, 11, "random"),
    ("pih_gym/PegInHole30-v1", (-5e-3, 5e-3), 3.0, 11, "random")])
def test_parking_the_far_pairs_changes_no_bit_of_an_episode(env_id, offset, seconds, seed,
                                                           policy_name):
    """The parked pairs could not have touched: a v1 episode with every pair checked and one
    with the far ones parked (the wall's far boxes, the slots of elements clear of the plate
    or of their box) are identical (observations and peak forces), through a drop into the
    hole (the third case inserts at 5.55 s) and random stiffness's fast slides."""
    checked, checked_parked = _v1_episode_digest(env_id, False, offset, seconds, seed,
                                                 policy_name)
    culled, culled_parked = _v1_episode_digest(env_id, True, offset, seconds, seed,
                                               policy_name)
    assert checked == culled
    assert culled_parked > checked_parked  # (some slots have no box: parked)


#: Digests of five seeded v1 episodes (3 s; the last 8 s; analytic and random actions, both
#: pegs, at contact) computed with the code before the box-level parking (commit 6c8c839): a
#: change of the pairs' bookkeeping leaves v1 bit for bit.
V1_DIGESTS = ("0ea1f4e0fbdeb2ea", "0eb4d7bb28b4f3dd", "dcfbebfc9acf181d", "8f8a7479b645a6e7",
              "2c7938bb83f243ab")
V1_EPISODES = (("pih_gym/PegInHole-v1", (-0.005, -0.005), "analytic", 3.0),
               ("pih_gym/PegInHole30-v1", (0.005, 0.0), "analytic", 3.0),
               ("pih_gym/PegInHole-v1", (0.0, 0.005), "random", 3.0),
               ("pih_gym/PegInHole30-v1", (-0.005, 0.005), "random", 3.0),
               ("pih_gym/PegInHole-v1", (-0.005, 0.0), "analytic", 8.0))


@pytest.mark.slow
def test_v1_episodes_are_bit_for_bit_those_of_the_code_before_box_parking():
    assert _episode_digests(V1_EPISODES) == V1_DIGESTS


def test_an_element_is_clear_of_a_box_only_past_the_margin_along_one_of_its_axes():
    """:func:`_clear_of_box` by hand, against a 2 mm cube and a 20 µm margin: a 0.1 mm sphere
    5 µm inside or outside the margin above, below and beside the cube (beside and above: the
    corner counts only along one axis at a time); a capsule tilted by 0.1 rad reaches
    half-length · sin(0.1) lower."""
    from pih_gym.sim.pads import _clear_of_box

    box_pos, box_mat, box_half = np.zeros(3), np.eye(3).ravel(), np.array([1e-3, 1e-3, 1e-3])
    radius, margin = 1e-4, 2e-5

    def clear(z, axis=(0.0, 0.0, 0.0), half=0.0, x=0.0):
        return _clear_of_box(x, 0.0, z, *axis, radius, half, box_pos, box_mat, box_half,
                             margin)

    top = box_half[2] + radius  # the sphere's centre height at touching
    assert not clear(top + margin - 5e-6) and clear(top + margin + 5e-6)
    assert not clear(-(top + margin - 5e-6)) and clear(-(top + margin + 5e-6))
    assert not clear(0.0, x=top + margin - 5e-6) and clear(0.0, x=top + margin + 5e-6)
    assert not clear(top, x=top)  # near the edge along both axes: not separated on either
    tilt = 0.1
    axis = (math.cos(tilt), 0.0, math.sin(tilt))
    reach = 1e-3 * math.sin(tilt)
    assert not clear(top + reach + margin - 5e-6, axis, 1e-3)
    assert clear(top + reach + margin + 5e-6, axis, 1e-3)


# ----------------------------------------------------------------------------- the env
def test_v1_is_the_machined_parts_and_v0_the_ideal_ones():
    v0, v1 = env_config("pih_gym/PegInHole-v0"), env_config("pih_gym/PegInHole30-v1")
    assert v0.scene.face_pads == "ring" and v0.scene.contact_sigma_m is None
    assert v0.randomization.hole_tilt_std_rad == 0.0
    assert v1.scene.peg_diameter_m == 0.030 and v1.scene.clearance_m == 420e-6
    for name, value in MACHINED_PARTS.items():
        section = v1.randomization if name == "hole_tilt_std_rad" else v1.scene
        assert getattr(section, name) == value
    assert v1.randomization.face_form_depth_range_m == pytest.approx((0.0, 2.0e-6))
    # keywords on top of the variant, in either spelling
    assert env_config("pih_gym/PegInHole-v1", {"scene.chamfer_m": 0.0}).scene.chamfer_m == 0.0


def test_v1_reset_draws_misalignment_and_form_and_reports_them():
    import gymnasium as gym

    env = gym.make("pih_gym/PegInHole-v1", max_episode_s=1.0)
    _, info = env.reset(seed=4)
    tilt, depth = info["hole_tilt_rad"], info["face_form_depth_m"]
    assert 0.0 < depth <= 0.02e-3 * 20 / 300
    assert 0.0 < np.linalg.norm(tilt) < 5e-3
    plant = env.unwrapped.loop.plant
    assert plant.face_form_depth_m == depth
    _, again = env.reset(seed=4)
    assert again["face_form_depth_m"] == depth and np.array_equal(again["hole_tilt_rad"], tilt)
    _, other = env.reset(seed=5)
    assert other["face_form_depth_m"] != depth
    _, fixed = env.reset(seed=5, options={"face_form_depth_m": 0.0, "hole_tilt": (0.0, 0.0)})
    assert fixed["face_form_depth_m"] == 0.0 and not np.any(fixed["hole_tilt_rad"])
    with pytest.raises(ValueError, match="face_form_depth_m"):
        env.reset(options={"face_form_depth_m": -1.0})


DRAWS = """
import sys, warnings
warnings.simplefilter("ignore")
import gymnasium as gym, numpy as np
import pih_gym
env = gym.make(sys.argv[1], max_episode_s=0.5)
obs, info = env.reset(seed=int(sys.argv[2]))
for _ in range(5):
    obs, *_ = env.step(np.zeros(env.action_space.shape, dtype=np.float32))
print(repr((info["hole_tilt_rad"].tolist(), info["face_form_depth_m"], obs.tobytes().hex())))
"""


@pytest.mark.slow  # fresh interpreters
def test_v1_seeded_draws_are_reproducible_across_processes():
    def run(seed):
        return subprocess.run([sys.executable, "-c", DRAWS, "pih_gym/PegInHole30-v1", str(seed)],
                              check=True, capture_output=True, text=True,
                              timeout=300).stdout.strip().splitlines()[-1]

    first = run(9)
    assert run(9) == first
    assert run(10) != first


def test_a_v1_plant_pickles_and_the_copy_steps_identically():
    from pih_gym.sim.plant import Plant

    plant = Plant(_machined(hole_offset_m=(-5e-3, 0.0)))
    torques = np.zeros(6)
    for _ in range(5):
        plant.step(torques)
    copy = pickle.loads(pickle.dumps(plant))
    for _ in range(300):
        plant.step(torques)
        copy.step(torques)
    assert np.array_equal(plant.joint_positions(), copy.joint_positions())


#: Digests of three seeded v0 episodes (3 s, analytic on both pegs and random actions, at
#: contact) computed with the code before v1 existed (commit 2164eb1): v0 stays bit for bit.
V0_DIGESTS = ("ab9785d51b0f9f7c", "42d64584711f22a8", "d795ec127e3d710b")

V0_EPISODES = (("pih_gym/PegInHole-v0", (-0.005, -0.005), "analytic", 3.0),
               ("pih_gym/PegInHole30-v0", (0.005, 0.0), "analytic", 3.0),
               ("pih_gym/PegInHole-v0", (0.0, 0.005), "random", 3.0))

#: The digests' script, run in a fresh process: each episode (env id, hole offset, "analytic"
#: or "random" actions, seconds) at μ 0.1 from seed 11, its observations, rewards and peak
#: forces hashed.
EPISODES_SCRIPT = """
import hashlib, warnings
warnings.simplefilter("ignore")
import gymnasium as gym, numpy as np
import pih_gym
from pih_gym.policies import baseline_policy
out = []
for env_id, offset, policy, seconds in EPISODES:
    env = gym.make(env_id, max_episode_s=seconds, friction=0.1)
    pol = baseline_policy("analytic", env.unwrapped.config)
    digest = hashlib.sha256()
    obs, info = env.reset(seed=11, options={"hole_offset": offset})
    digest.update(obs.tobytes())
    rng = np.random.default_rng(11)
    while True:
        a = (pol.predict(obs, deterministic=True)[0] if policy == "analytic"
             else rng.uniform(-1, 1, env.action_space.shape).astype(np.float32))
        obs, reward, terminated, truncated, info = env.step(a)
        digest.update(obs.tobytes()); digest.update(np.float64(reward).tobytes())
        digest.update(np.float64(info["max_force_n"]).tobytes())
        if terminated or truncated:
            break
    out.append(digest.hexdigest()[:16])
print(" ".join(out))
"""


def _episode_digests(episodes) -> tuple[str, ...]:
    script = EPISODES_SCRIPT.replace("EPISODES:", f"{episodes!r}:")
    out = subprocess.run([sys.executable, "-c", script], check=True, capture_output=True,
                         text=True, timeout=600).stdout.strip().splitlines()[-1]
    return tuple(out.split())


@pytest.mark.slow
def test_v0_episodes_are_bit_for_bit_those_of_the_code_before_v1():
    assert _episode_digests(V0_EPISODES) == V0_DIGESTS


# ----------------------------------------------------------------------------- edge ring
def test_the_edge_break_ring_is_closed_and_inside_the_peg():
    """The 48 capsules of a 0.2 mm break join end to end, stand above the face (the pads carry
    a face pressed flat) and inside the wall's radius, and each touches the 45° cone."""
    scene = _machined()
    probe = Probe(scene)
    m = probe.model
    e, r = scene.peg_edge_break_m, scene.peg_radius_m
    tip_z = m.site_pos[m.site(TIP_SITE).id][2]
    ends = []
    for j in range(48):
        g = m.geom(f"peg_edge{j}").id
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, m.geom_quat[g])
        axis = rot.reshape(3, 3)[:, 2] * m.geom_size[g][1]
        ends.append((m.geom_pos[g] - axis, m.geom_pos[g] + axis))
        rho = m.geom_size[g][0]
        centre = m.geom_pos[g]
        assert tip_z - centre[2] - rho > 0.2 * e  # above the face
        assert np.hypot(*centre[:2]) + rho < r  # inside the wall
        # distance from the capsule's middle to the cone's mid-line point, along the normal
        radial, height = np.hypot(*centre[:2]), tip_z - centre[2]
        cone = (radial - height - (r - e)) / math.sqrt(2.0)  # signed distance to the cone
        assert cone == pytest.approx(-rho, abs=2e-5)  # (the chord's middle: 14 µm inside)
    for j in range(48):
        gaps = [np.linalg.norm(a - b) for a in ends[j] for b in ends[(j + 1) % 48]]
        assert min(gaps) < 1e-8


def test_a_peg_pressed_onto_the_chamfer_slides_in_without_impacts():
    """Pressed at 10 N with its edge over the hole's chamfer (0.3 mm off), the peg (free in x,
    y, z) slides down the 45° surfaces into the hole: the contact force stays within 3× the
    push and the peg ends centred within the clearance. (A sanity check of the ring and the
    slots on the slopes; the frustum it replaced passed it too: its kN impacts needed the
    arm's rocking, ``docs/fidelity/parts.md``, Changes.)"""
    offset = (-3e-4, 0.0)
    scene = _machined(face_form="flat", friction=0.1, hole_offset_m=offset)
    probe = Probe(scene, hold_xy=False)
    m, d = probe.model, probe.data
    peak = 0.0
    f6 = np.zeros(6)
    for _ in range(4):
        probe.press(PRESS_N, seconds=0.1)
        for i in range(d.ncon):
            mujoco.mj_contactForce(m, d, i, f6)
            peak = max(peak, abs(f6[0]))
    hole = d.site_xpos[m.site("hole").id]
    tip = d.site_xpos[probe.tip]
    assert hole[2] - tip[2] > 3e-4  # below the chamfer: in the hole
    assert np.hypot(*(tip[:2] - hole[:2])) < 0.5 * scene.clearance_m + 1e-5
    assert peak < 3.0 * PRESS_N
