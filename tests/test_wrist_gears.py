"""The wrist gears' compliance and lost motion (``SceneConfig.wrist_gear_*``, the option of
``docs/fidelity/parts.md``, "Wrist gear compliance and lost motion"): the slip element by hand,
where the hinges sit, what the controller sees, the loop under a torque against its hand
calculation, validation, and reproducibility."""

from __future__ import annotations

from dataclasses import replace

import gymnasium as gym
import numpy as np
import pytest

import pih_gym  # noqa: F401  (registers the envs)
from pih_gym.envs.registry import env_config
from pih_gym.sim.gear import slip_step
from pih_gym.sim.plant import Plant
from pih_gym.sim.scene import GEAR_JOINTS, TOOL_BODY, gear_mode_rad_s

K1 = 8.1e3  # N·m/rad: parts.md's traced value (size 17, ratio 50)
PLAY = 2.9e-4  # rad: 1 arcmin
SLIP = 0.48  # N·m


def _scene(**changes):
    scene = env_config("pih_gym/PegInHole-v1").scene
    gears = dict(wrist_gear_stiffness_nm_rad=(K1, K1), wrist_gear_lost_motion_rad=PLAY,
                 wrist_gear_slip_torque_nm=SLIP)
    return replace(scene, **{**gears, **changes})


def _slip_after(twists, stiffness=K1, slip_torque=SLIP, half=0.5 * PLAY):
    qpos, spring = np.zeros(1), np.zeros(1)
    out = []
    for theta in twists:
        qpos[0] = theta
        slip_step(qpos, spring, np.zeros(1, dtype=np.int64), np.array([stiffness]),
                  slip_torque, half)
        out.append(spring[0])
    return np.array(out)


def test_slip_step_holds_within_the_break_away_torque_and_slides_to_its_travel():
    reach = SLIP / K1  # the twist the spring takes before the slider moves
    s = _slip_after([0.5 * reach, 0.99 * reach, reach + 1e-5, reach + 1e-4, reach + 1e-3])
    np.testing.assert_allclose(s[:2], 0.0)  # within τ_s: stuck
    np.testing.assert_allclose(s[2:4], [1e-5, 1e-4])  # sliding: the torque stays τ_s
    assert s[4] == pytest.approx(0.5 * PLAY)  # at the end of its travel
    # Unloading: the slider stays until the torque reverses past τ_s, then slides back.
    half = 0.5 * PLAY
    s = _slip_after([reach + 1e-3, half, half - 0.99 * reach, half - reach - 1e-5, -1e-3])
    np.testing.assert_allclose(s, [half, half, half, half - 1e-5, -half])
    # No break-away torque: free play within ±b/2.
    np.testing.assert_allclose(_slip_after([1e-4, -1e-4, 1e-3], slip_torque=0.0),
                               [1e-4, -1e-4, 0.5 * PLAY])


def test_gear_hinges_sit_at_the_wrist_centre_along_joints_4_and_5():
    plant = Plant(_scene())
    model, data = plant.model, plant.data
    assert (model.nq, model.nv) == (8, 8)
    centre = data.xanchor[model.joint("joint5").id]
    for joint in ("joint4", "joint6"):  # a spherical wrist: its axes meet at the centre
        j = model.joint(joint).id
        offset = centre - data.xanchor[j]
        assert np.linalg.norm(np.cross(offset, data.xaxis[j])) < 1e-6
    for gear, joint in zip(GEAR_JOINTS, ("joint4", "joint5"), strict=True):
        g, j = model.joint(gear).id, model.joint(joint).id
        np.testing.assert_allclose(data.xanchor[g], centre, atol=1e-9)
        np.testing.assert_allclose(data.xaxis[g], data.xaxis[j], atol=1e-6)
        assert model.jnt_stiffness[g] == K1
    # Modes: √(K1 / I), I the tool's and peg's inertia about each axis; damping 2 ζ √(K1 I).
    omega = gear_mode_rad_s(model)
    assert np.all(omega * model.opt.timestep < 1.0)
    dofs = [model.joint(name).dofadr[0] for name in GEAR_JOINTS]
    np.testing.assert_allclose(model.dof_damping[dofs], 2 * 0.05 * K1 / omega)


def test_the_controller_sees_the_encoders_and_a_rigid_arm():
    plant = Plant(_scene())
    assert "gear4" not in Plant.robot_description(plant.scene)
    plant.data.qpos[6:] = (1e-3, -2e-3)  # twist the gears
    q, v, reading = np.zeros(6), np.zeros(6), np.zeros(6)
    plant.read_robot_interface(q, v, reading)
    np.testing.assert_array_equal(q, plant.data.qpos[:6])
    np.testing.assert_array_equal(plant.joint_positions(), plant.data.qpos[:6])
    plant.reset()
    np.testing.assert_array_equal(plant.data.qpos[6:], 0.0)


def _torque_loop(amplitude_nm, slip_torque=SLIP, period_s=2.0):
    """Gear 5's twist under a slow sinusoidal torque on the tool about its axis (gravity off,
    the arm locked by a friction far above the load): (torque, twist, slider) per tick."""
    plant = Plant(_scene(wrist_gear_slip_torque_nm=slip_torque))
    model, data = plant.model, plant.data
    model.opt.gravity[:] = 0.0
    model.dof_frictionloss[:6] = 1e3
    gear5 = model.joint("gear5")
    axis = data.xaxis[gear5.id].copy()
    tool = model.body(TOOL_BODY).id
    rows = []
    ticks = round(1.5 * period_s / plant.sampling_time_s)
    for k in range(ticks):
        torque = amplitude_nm * np.sin(2 * np.pi * k * plant.sampling_time_s / period_s)
        data.xfrc_applied[tool, 3:] = torque * axis
        assert plant.step(np.zeros(6))
        rows.append((torque, data.qpos[gear5.qposadr[0]], model.qpos_spring[gear5.qposadr[0]]))
    return np.array(rows)


def test_lost_motion_loop_against_its_hand_calculation():
    """Loaded to ±1 N·m (past τ_s = 0.48): elastic slope 1 / K1, the slider at ±b/2 at the
    peaks, the twist at zero torque b/2 off either way (the loop's width is b, the hysteresis
    loss). Loaded to ±0.3 N·m (within τ_s): the spring alone, no slip."""
    rows = _torque_loop(1.0)
    torque, twist, slider = rows.T
    peak = np.argmax(torque)
    assert twist[peak] == pytest.approx(1.0 / K1 + 0.5 * PLAY, rel=0.02)
    assert slider[peak] == pytest.approx(0.5 * PLAY)
    # Zero crossings after the first peak: going down (slider at +b/2), then going up (−b/2).
    down = peak + np.argmin(np.abs(torque[peak:peak + 1000]))
    up = down + 1000
    assert twist[down] == pytest.approx(0.5 * PLAY, rel=0.03)
    assert twist[up] == pytest.approx(-0.5 * PLAY, rel=0.03)
    assert twist[down] - twist[up] == pytest.approx(PLAY, rel=0.03)
    small = _torque_loop(0.3)
    np.testing.assert_array_equal(small[:, 2], 0.0)
    np.testing.assert_allclose(small[:, 1], small[:, 0] / K1, atol=0.02 * 0.3 / K1)


@pytest.mark.parametrize("changes, name", [
    ({"wrist_gear_stiffness_nm_rad": None}, "wrist_gear_stiffness_nm_rad"),  # play needs a spring
    ({"wrist_gear_stiffness_nm_rad": (K1, -1.0)}, "wrist_gear_stiffness_nm_rad"),
    ({"wrist_gear_stiffness_nm_rad": (K1,)}, "wrist_gear_stiffness_nm_rad"),
    ({"wrist_gear_lost_motion_rad": -1e-4}, "wrist_gear_lost_motion_rad"),
    ({"wrist_gear_lost_motion_rad": 0.1}, "wrist_gear_lost_motion_rad"),
    ({"wrist_gear_slip_torque_nm": float("nan")}, "wrist_gear_slip_torque_nm"),
    ({"wrist_gear_slip_torque_nm": 11.0}, "wrist_gear_slip_torque_nm"),  # joint 5's limit
    ({"wrist_gear_damping_ratio": -0.1}, "wrist_gear_damping_ratio"),
])
def test_bad_gear_fields_are_refused_by_name(changes, name):
    with pytest.raises(ValueError, match=name):
        _scene(**changes)


def test_a_gear_mode_too_fast_for_the_step_is_refused():
    with pytest.raises(ValueError, match=r"wrist_gear_stiffness_nm_rad.*ω·dt"):
        Plant(_scene(wrist_gear_stiffness_nm_rad=(1e6, K1)))


def test_same_seed_same_trajectory_with_the_slip_reset_between_episodes():
    env = gym.make("pih_gym/PegInHole-v1", max_episode_s=1.0, wrist_gear_stiffness_nm_rad=(K1, K1),
                   wrist_gear_lost_motion_rad=PLAY, wrist_gear_slip_torque_nm=0.0)
    plant = env.unwrapped.loop.plant
    runs, sliders = [], []
    for _ in range(2):
        obs, _ = env.reset(seed=11, options={"hole_offset": (-5e-3, 0.0)})
        trajectory = [obs]
        sliders.append([plant.model.qpos_spring[6:].copy()])  # after the reset's settling
        for _ in range(10):
            obs, *_ = env.step(np.zeros(env.action_space.shape))
            trajectory.append(obs)
        sliders[-1].append(plant.model.qpos_spring[6:].copy())
        runs.append(np.array(trajectory))
    np.testing.assert_array_equal(runs[0], runs[1])
    np.testing.assert_array_equal(sliders[0], sliders[1])
    assert not np.array_equal(sliders[0][0], sliders[0][1])  # free play: the slider moved
    env.close()


@pytest.mark.parametrize("env_id", ["pih_gym/PegInHole-v1", "pih_gym/PegInHole30-v1"])
def test_extreme_stiffness_on_geared_wrists_steps_without_a_warning(env_id):
    """The corners of the action box with free play in the gears: finite observations, no
    divergence, no MuJoCo warning."""
    env = gym.make(env_id, max_episode_s=2.0, wrist_gear_stiffness_nm_rad=(K1, K1),
                   wrist_gear_lost_motion_rad=PLAY)
    plant = env.unwrapped.loop.plant
    rng = np.random.default_rng(3)
    for seed in (1, 2):
        env.reset(seed=seed)
        done = False
        while not done:
            corner = np.where(rng.random(env.action_space.shape) < 0.5, env.action_space.low,
                              env.action_space.high)
            obs, _, terminated, truncated, info = env.step(corner)
            assert np.all(np.isfinite(obs))
            done = terminated or truncated
        assert not info.get("diverged") and plant.warning_counts() == {}
    env.close()
