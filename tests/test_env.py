"""The Gymnasium env ``pih_gym/PegInHole-v0``: registration, spaces, reward, seeding, info,
rendering, and the paper's mechanism as a physics test.

Short episodes (``max_episode_s=1.0``, 20 agent steps) wherever the full 15 s are not needed.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from gymnasium.utils.passive_env_checker import env_render_passive_checker
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import pih_gym
from pih_gym import stiffness as st
from pih_gym.envs.actions import ACTION_MODES
from pih_gym.envs.peg_in_hole import REWARD_TERMS
from pih_gym.sim.scene import TOOL_BODY

ENV_ID = "pih_gym/PegInHole-v0"
SHORT = {"max_episode_s": 1.0, "max_episode_steps": 20}
ACTION_SIZES = {"offdiag": 15, "paper": 2, "offdiag+diag": 21, "symmetric": 2}
INFO_KEYS = ("is_success", "insertion_depth_m", "lateral_error_m", "hole_offset_m", "friction",
             "stiffness", "stiffness_eigenvalues", "max_force_n", "sim_time_s",
             "insertion_time_s", "hunting_width_m", "diverged", "mujoco_warnings")


def _make(env_id: str = ENV_ID, **kwargs) -> gym.Env:
    return gym.make(env_id, **{**SHORT, **kwargs})


def _rollout(env: gym.Env, seed: int | None, actions: np.ndarray, options=None):
    """Reset (with ``seed``) and step through ``actions`` until the episode ends; returns
    ``(observations, rewards, infos)`` including the reset's."""
    obs, info = env.reset(seed=seed, options=options)
    observations, rewards, infos = [obs], [], [info]
    for action in actions:
        obs, reward, terminated, truncated, info = env.step(action)
        observations.append(obs)
        rewards.append(reward)
        infos.append(info)
        if terminated or truncated:
            break
    return observations, rewards, infos


def _random_actions(env: gym.Env, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(-1.0, 1.0, (n, *env.action_space.shape)).astype(np.float32)


def _assert_infos_equal(a: dict, b: dict) -> None:
    assert a.keys() == b.keys()
    for key in a:
        if a[key] is None or b[key] is None:
            assert a[key] is b[key], key
        else:
            np.testing.assert_array_equal(np.asarray(a[key]), np.asarray(b[key]), err_msg=key)


# ----------------------------------------------------------------------------- registration
@pytest.mark.parametrize("env_id", pih_gym.ENV_IDS)
def test_gymnasium_and_sb3_checkers_pass_without_warnings(env_id):
    env = gym.make(env_id)
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            # The render check would also make a "human" env (MuJoCo's GLFW viewer), which a
            # headless machine cannot open; rgb_array rendering is checked below.
            gym_check_env(env.unwrapped, skip_render_check=True)
            sb3_check_env(env.unwrapped, warn=True)
        assert [str(w.message) for w in caught] == []
    finally:
        env.close()


def test_registered_ids_and_their_pegs():
    assert set(pih_gym.ENV_IDS) <= set(gym.registry)
    diameters = {}
    for env_id in pih_gym.ENV_IDS:
        env = gym.make(env_id)
        scene = env.unwrapped.config.scene
        diameters[env_id] = (scene.peg_diameter_m, scene.clearance_m)
        assert env.spec.max_episode_steps == env.unwrapped.config.max_episode_steps
        env.close()
    assert diameters["pih_gym/PegInHole-v0"] == (0.020, 40e-6)
    assert diameters["pih_gym/PegInHole30-v0"] == (0.030, 420e-6)


def test_module_form_makes_the_env_in_a_fresh_interpreter():
    code = textwrap.dedent("""
        import sys
        import gymnasium as gym
        assert "pih_gym" not in sys.modules
        env = gym.make("pih_gym:pih_gym/PegInHole-v0", max_episode_s=1.0, max_episode_steps=20)
        obs, info = env.reset(seed=0)
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        print(env.spec.id, env.spec.max_episode_steps, obs.shape[0], type(env.unwrapped).__name__)
    """)
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            timeout=120, check=False)
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == ["pih_gym/PegInHole-v0", "20", "12", "PegInHoleEnv"]


def test_kwargs_override_config_fields_and_reach_the_simulation():
    env = _make(peg_diameter_m=0.030, clearance_m=420e-6, friction=0.25, action_mode="paper",
                reward_progress=5.0)
    cfg = env.unwrapped.config
    assert cfg.scene.peg_diameter_m == 0.030
    assert cfg.scene.friction == 0.25
    assert cfg.action.mode == "paper"
    assert cfg.reward.progress == 5.0
    assert env.action_space.shape == (2,)
    model = env.unwrapped.loop.plant.model
    assert model.geom("peg_wall").size[0] == pytest.approx(0.015)
    _, info = env.reset(seed=0)
    assert info["friction"] == 0.25
    np.testing.assert_array_equal(model.pair_friction[:, :2], 0.25)
    env.close()


def test_reward_weight_kwarg_scales_its_term():
    actions = np.zeros((20, 15), np.float32)
    terms = []
    for weight in (100.0, 5.0):
        env = _make(reward_progress=weight)
        _, _, infos = _rollout(env, 3, actions)
        terms.append(np.array([i["reward_progress"] for i in infos[1:]]))
        env.close()
    assert np.any(terms[0] != 0.0)
    np.testing.assert_allclose(terms[1], terms[0] * 0.05, rtol=1e-12, atol=1e-15)


def test_unknown_kwarg_raises_naming_it():
    with pytest.raises(ValueError, match="peg_diamter_m"):
        gym.make(ENV_ID, peg_diamter_m=0.03)


@pytest.mark.parametrize("steps_per_action", [50, 25])
def test_dt_is_the_agent_period(steps_per_action):
    env = _make(control_steps_per_action=steps_per_action)
    u = env.unwrapped
    assert u.config.control_steps_per_action == steps_per_action
    assert u.dt == pytest.approx(steps_per_action * 0.001, rel=1e-12)
    assert u.metadata["render_fps"] == round(1.0 / u.dt)
    _, info = env.reset(seed=0)
    assert info["sim_time_s"] == 0.0
    for k in range(1, 4):
        _, _, _, _, info = env.step(np.zeros(15, np.float32))
        assert info["sim_time_s"] == pytest.approx(k * u.dt, abs=1e-9)
    env.close()


def test_default_episode_length_matches_spec():
    env = gym.make(ENV_ID)
    cfg = env.unwrapped.config
    assert env.spec.max_episode_steps == cfg.max_episode_steps
    assert cfg.max_episode_steps == round(cfg.max_episode_s / cfg.agent_period_s) == 300
    env.close()


def test_env_truncates_itself_at_the_configured_length():
    env = _make()
    _, _, infos = _rollout(env, 0, np.zeros((100, 15), np.float32))
    assert len(infos) - 1 == 20
    env.close()


# ----------------------------------------------------------------------------- spaces
@pytest.mark.parametrize("mode", ACTION_MODES)
def test_action_space_per_mode(mode):
    env = _make(action_mode=mode)
    space = env.action_space
    assert isinstance(space, gym.spaces.Box)
    assert space.dtype == np.float32
    assert space.shape == (ACTION_SIZES[mode],)
    np.testing.assert_array_equal(space.low, -1.0)
    np.testing.assert_array_equal(space.high, 1.0)
    env.close()


@pytest.mark.parametrize(
    ("flags", "size"),
    [({}, 12), ({"observe_velocity": True}, 18),
     ({"observe_velocity": True, "observe_stiffness": True}, 39)],
)
def test_observation_in_bounds_and_finite_under_random_actions(flags, size):
    env = _make(action_mode="offdiag+diag", **flags)
    space = env.observation_space
    assert space.dtype == np.float32 and space.shape == (size,)
    observations, _, _ = _rollout(env, 7, _random_actions(env, 20, seed=7))
    assert len(observations) == 21
    for obs in observations:
        assert obs.dtype == np.float32 and obs.shape == (size,)
        assert np.all(np.isfinite(obs))
        assert space.contains(obs)
    env.close()


# ----------------------------------------------------------------------------- reward
def _assert_reward_is_sum_of_terms(rewards, infos):
    for reward, info in zip(rewards, infos[1:], strict=True):
        total = sum(info[f"reward_{term}"] for term in REWARD_TERMS)
        assert reward == pytest.approx(total, rel=1e-12, abs=1e-12)


def test_reward_is_sum_of_its_terms_under_random_actions():
    env = _make()
    _, rewards, infos = _rollout(env, 11, _random_actions(env, 20, seed=11))
    _assert_reward_is_sum_of_terms(rewards, infos)
    w = env.unwrapped.config.reward
    for info in infos[1:]:
        assert info["reward_time"] == -w.time
        assert info["reward_force"] <= 0.0
        assert info["reward_success"] == 0.0
        assert info["reward_failure"] == (-w.failure if info["failure"] else 0.0)
    env.close()


def test_failure_costs_its_weight_once():
    """A huge cross term drives the peg into the plate: the step-mean force limit ends the
    episode with the failure term paid once."""
    env = _make(reward_failure=7.0, coupling_range=5e4)
    env.reset(seed=0, options={"hole_offset": (0.004, 0.0)})
    action = np.zeros(15, np.float32)
    action[2] = 1.0  # k_{x z} at +1000 N/m: pushes sideways as the command goes down
    action[[3, 4, 5, 6, 7, 8]] = 1.0
    infos = []
    for _ in range(60):
        *_, terminated, truncated, info = env.step(action)
        infos.append(info)
        if terminated or truncated:
            break
    assert terminated and infos[-1]["failure"] and not infos[-1]["is_success"]
    assert infos[-1]["reward_failure"] == -7.0
    assert all(i["reward_failure"] == 0.0 for i in infos[:-1])
    env.close()


def test_reward_terms_of_a_successful_insertion():
    """Hole straight below the peg: it inserts; the bonus is paid once, and the progress terms
    add up to weight × (initial distance − final distance)."""
    env = gym.make(ENV_ID)
    _, rewards, infos = _rollout(env, 0, np.zeros((160, 15), np.float32),
                                 options={"hole_offset": (0.0, 0.0)})
    _assert_reward_is_sum_of_terms(rewards, infos)
    cfg = env.unwrapped.config
    assert infos[-1]["is_success"] and infos[-1]["insertion_depth_m"] >= cfg.success_depth_m
    bonuses = [i["reward_success"] for i in infos[1:]]
    assert bonuses[-1] == cfg.reward.success and sum(bonuses) == cfg.reward.success

    def distance(info):
        return info["lateral_error_m"] + max(0.0, cfg.success_depth_m - info["insertion_depth_m"])

    progress = sum(i["reward_progress"] for i in infos[1:])
    assert progress == pytest.approx(
        cfg.reward.progress * (distance(infos[0]) - distance(infos[-1])), rel=1e-9)
    assert infos[-1]["insertion_time_s"] == pytest.approx(infos[-1]["sim_time_s"])
    env.close()


# ----------------------------------------------------------------------------- seeding
def test_same_seed_same_episodes_different_seed_different():
    def two_episodes(seed):
        env = _make()
        actions = _random_actions(env, 20, seed=1)
        first = _rollout(env, seed, actions)
        second = _rollout(env, None, actions)  # continues the seeded RNG
        env.close()
        return first, second

    run_a, run_b, run_c = two_episodes(123), two_episodes(123), two_episodes(124)
    for (obs_a, rew_a, info_a), (obs_b, rew_b, info_b) in zip(run_a, run_b, strict=True):
        np.testing.assert_array_equal(np.array(obs_a), np.array(obs_b))
        assert rew_a == rew_b
        for ia, ib in zip(info_a, info_b, strict=True):
            _assert_infos_equal(ia, ib)
    # The two episodes of one run differ (a new hole offset), and so does another seed. (The
    # true offset shows in the privileged lateral error; see the hole_offset_m test.)
    assert run_a[0][2][0]["lateral_error_m"] != run_a[1][2][0]["lateral_error_m"]
    for episode_a, episode_c in zip(run_a, run_c, strict=True):
        assert episode_a[2][0]["lateral_error_m"] != episode_c[2][0]["lateral_error_m"]
        assert not np.array_equal(np.array(episode_a[0]), np.array(episode_c[0]))


def test_reset_with_the_same_seed_replays_the_episode_on_the_same_env():
    env = _make()
    actions = _random_actions(env, 20, seed=2)
    obs_a, rew_a, info_a = _rollout(env, 5, actions)
    obs_b, rew_b, info_b = _rollout(env, 5, actions)
    env.close()
    np.testing.assert_array_equal(np.array(obs_a), np.array(obs_b))
    assert rew_a == rew_b
    for ia, ib in zip(info_a, info_b, strict=True):
        _assert_infos_equal(ia, ib)


def test_reset_info_reports_the_initial_stiffness():
    env = _make()
    initial = env.unwrapped.config.action.to_stiffness(np.zeros(15))
    _rollout(env, 0, np.ones((20, 15), np.float32))
    _, info = env.reset(seed=0)
    env.close()
    np.testing.assert_array_equal(info["stiffness"], initial)


def test_reset_option_hole_offset_places_the_hole():
    env = _make()
    plant = env.unwrapped.loop.plant
    nominal = np.array(env.unwrapped.config.scene.nominal_hole_position_m)
    for seed in (0, 1):
        obs, info = env.reset(seed=seed, options={"hole_offset": (0.003, -0.002)})
        hole, _ = plant.hole_pose()
        np.testing.assert_allclose(hole[:2] - nominal[:2], [0.003, -0.002], atol=1e-12)
        assert info["lateral_error_m"] == pytest.approx(np.hypot(0.003, 0.002), abs=1e-6)
        # The observation is relative to the nominal hole: it does not reveal the offset.
        np.testing.assert_allclose(obs[6:8], 0.0, atol=1e-6)
    env.close()


def test_info_reports_the_hole_offset_and_friction_of_the_episode():
    env = _make()
    _, info = env.reset(seed=0, options={"hole_offset": (0.003, -0.002), "friction": 0.3})
    np.testing.assert_array_equal(env.unwrapped.loop.plant.model.pair_friction[:, :2], 0.3)
    _, _, _, _, step_info = env.step(np.zeros(15, np.float32))
    env.close()
    for i in (info, step_info):
        np.testing.assert_array_equal(i["hole_offset_m"], [0.003, -0.002])
        assert i["friction"] == 0.3


def test_info_hole_offset_is_uniform_in_the_configured_square():
    env = _make()
    offsets = np.array([env.reset(seed=s)[1]["hole_offset_m"] for s in range(40)])
    half = env.unwrapped.config.randomization.hole_offset_half_range_m
    env.close()
    assert np.all(np.abs(offsets) <= half)
    assert np.ptp(offsets, axis=0).min() > half  # spread over the square, not a constant


@pytest.mark.parametrize(
    ("options", "message"),
    [({"hole_ofset": (0.0, 0.0)}, "hole_ofset"),
     ({"hole_offset": (0.0, 0.0, 0.0)}, "hole_offset"),
     ({"hole_offset": (np.nan, 0.0)}, "hole_offset")],
)
def test_bad_reset_option_raises(options, message):
    env = _make()
    with pytest.raises(ValueError, match=message):
        env.reset(seed=0, options=options)
    env.close()


# ----------------------------------------------------------------------------- actions
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_action_raises_before_the_physics(bad):
    env = _make()
    env.reset(seed=0)
    env.step(np.zeros(15, np.float32))
    u = env.unwrapped
    qpos, time_s = u.loop.plant.data.qpos.copy(), u.loop.time_s
    stiffness = u.loop.controller.stiffness.copy()
    action = np.zeros(15, np.float32)
    action[4] = bad
    with pytest.raises(ValueError, match="NaN or inf"):
        env.step(action)
    assert u.loop.time_s == time_s
    np.testing.assert_array_equal(u.loop.plant.data.qpos, qpos)
    np.testing.assert_array_equal(u.loop.controller.stiffness, stiffness)
    env.step(np.zeros(15, np.float32))  # still usable
    env.close()


def test_wrong_action_shape_raises():
    env = _make()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="15 entries"):
        env.step(np.zeros(2, np.float32))
    env.close()


def test_out_of_range_actions_are_clipped():
    raw = 3.0 * _random_actions(_make(), 10, seed=9)
    clipped = np.clip(raw, -1.0, 1.0)
    env_raw, env_clipped = _make(), _make()
    obs_raw, _, info_raw = _rollout(env_raw, 4, raw)
    obs_clipped, _, info_clipped = _rollout(env_clipped, 4, clipped)
    scaling = env_raw.unwrapped.config.action
    for action, info_r, info_c in zip(clipped, info_raw[1:], info_clipped[1:], strict=True):
        np.testing.assert_array_equal(info_r["stiffness"], scaling.to_stiffness(action))
        np.testing.assert_array_equal(info_r["stiffness"], info_c["stiffness"])
    np.testing.assert_array_equal(np.array(obs_raw), np.array(obs_clipped))
    env_raw.close()
    env_clipped.close()


# ----------------------------------------------------------------------------- info
@pytest.mark.parametrize("mode", ACTION_MODES)
def test_info_contents(mode):
    env = _make(action_mode=mode)
    cfg = env.unwrapped.config
    _, _, infos = _rollout(env, 1, _random_actions(env, 20, seed=3))
    previous_max_force = 0.0
    for step, info in enumerate(infos):
        assert set(INFO_KEYS) <= info.keys()
        assert isinstance(info["is_success"], bool) and isinstance(info["diverged"], bool)
        assert not info["diverged"]
        assert info["insertion_depth_m"] >= 0.0 and info["lateral_error_m"] >= 0.0
        assert np.shape(info["hole_offset_m"]) == (2,)
        k = info["stiffness"]
        assert k.shape == (6, 6)
        eig = info["stiffness_eigenvalues"]
        if mode == "symmetric":
            np.testing.assert_allclose(np.sort(np.real(eig)), np.linalg.eigvalsh(k), rtol=1e-9)
            assert np.all(np.real(eig) > 0)
        else:
            assert st.is_triangular(k)
            np.testing.assert_array_equal(eig, np.diag(k))
        assert info["hunting_width_m"] == pytest.approx(
            st.hunting_width_m(k, cfg.hunting_force_error_n, cfg.scene.peg_radius_m))
        assert info["hunting_width_m"] > 0.0
        assert info["max_force_n"] >= previous_max_force
        previous_max_force = info["max_force_n"]
        assert info["sim_time_s"] == pytest.approx(step * cfg.agent_period_s, abs=1e-9)
        if step > 0:
            assert isinstance(info["failure"], bool)
            np.testing.assert_array_equal(
                k, cfg.action.to_stiffness(_random_actions(env, 20, seed=3)[step - 1]))
    assert previous_max_force > 1.0  # the peg touched the plate within the second
    env.close()


# ----------------------------------------------------------------------------- rendering
def _orange_fraction(frame: np.ndarray) -> float:
    """Share of pixels in the peg's orange (rgba 0.85, 0.6, 0.2): red > green > blue."""
    px = frame.reshape(-1, 3).astype(int)
    return float(np.mean((px[:, 0] > px[:, 1] + 40) & (px[:, 1] > px[:, 2] + 30)))


def test_rgb_array_frame_shows_the_peg():
    env = _make(render_mode="rgb_array")
    env.reset(seed=0)
    for _ in range(10):  # 0.5 s: the peg is on the plate
        env.step(np.zeros(15, np.float32))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        env_render_passive_checker(env.unwrapped)
    assert [str(w.message) for w in caught] == []
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert frame.shape[0] >= 240 and frame.shape[1] >= 320
    assert frame.std() > 20.0  # not blank
    # The peg: its orange covers > 1 % of the frame, and hiding its geoms removes it.
    model = env.unwrapped.loop.plant.model
    peg = model.geom_bodyid == model.body(TOOL_BODY).id
    rgba = model.geom_rgba.copy()
    model.geom_rgba[peg, 3] = 0.0
    hidden = env.render()
    model.geom_rgba[:] = rgba
    assert _orange_fraction(frame) > 0.01
    assert _orange_fraction(hidden) < 0.001
    changed = np.mean(np.abs(frame.astype(int) - hidden.astype(int)).sum(axis=2) > 30)
    assert changed > 0.02
    env.close()


def test_render_without_render_mode_warns_naming_the_fix_and_returns_none():
    env = _make()
    env.reset(seed=0)
    with pytest.warns(UserWarning, match='render_mode="rgb_array"'):
        assert env.render() is None
    env.close()


# ----------------------------------------------------------------------------- the mechanism
#: The paper grid's off-centre locations (hole offset from the nominal position) [mm].
GRID = [(5, 0), (-5, 0), (0, 5), (0, -5), (5, 5), (5, -5), (-5, 5), (-5, -5)]
#: Measured at μ = 0.1 (the env default), 20 mm peg; see the test's docstring.
_NO_INDUCTION = {
    (-5, 0): "measured: analytic 5.00 → min 4.90, final 4.93 mm; the real tool tilts −0.4 mrad "
             "about y (admittance Δr_y ≈ −0.02 mrad), the face rests on the pads by the hole "
             "rim (2–6 contacts) and |τ_y| ≤ 0.01 N·m instead of f_z·l ≈ 0.054 N·m, so the cross "
             "term commands < 0.2 mm",
}


def _mechanism_case(location):
    reason = _NO_INDUCTION.get(location)
    marks = [pytest.mark.xfail(strict=True, reason=reason)] if reason else []
    return pytest.param(location, marks=marks, id=f"{location[0]:+d},{location[1]:+d}mm")


def _lateral_errors(env, action, offset_m):
    _, _, infos = _rollout(env, 0, np.tile(action, (env.spec.max_episode_steps, 1)),
                           options={"hole_offset": offset_m})
    return np.array([i["lateral_error_m"] for i in infos]), infos[-1]["is_success"]


@pytest.mark.parametrize("location", [_mechanism_case(loc) for loc in GRID])
@pytest.mark.slow  # 8 long episodes
def test_analytic_cross_terms_move_the_peg_toward_the_hole(location):
    """Paper Sec. II-C: the off-diagonal k_{x r_y}, k_{y r_x} turn the contact moment of a peg
    resting off the hole into a displacement toward it; with zero off-diagonals the peg stays.

    8 s episodes without sensor noise (as measured) at the default friction μ = 0.1, the
    analytic design for δ_set = 5 mm
    (``analytic_design_for_peg``) vs. the all-zero off-diagonal action. Statistic: the mean
    lateral error over the last second (20 agent steps), against the start. Induction: success,
    or ≥ 10 % less lateral error than at the start (0.5 / 0.7 mm); no induction: within 2 %
    (0.1 / 0.14 mm) of the start and no success. The design's quasi-static shift is 5 mm
    (4.1 mm at 7.07 mm) at μ = 0, at least 3 mm (2.1 mm) at μ = 0.1; the measured shifts are
    smaller (README / report), the direction holds.
    """
    env = gym.make(ENV_ID, max_episode_s=8.0, max_episode_steps=160,
                   **{"sensor.force_noise_std_n": 0.0}, torque_noise_std_nm=0.0)
    cfg = env.unwrapped.config
    design = st.analytic_design_for_peg(0.005, cfg.scene.peg_radius_m, cfg.scene.hole_radius_m,
                                        cfg.command_depth_m)
    analytic = cfg.action.from_stiffness(design).astype(np.float32)
    zero = np.zeros(cfg.action.size, np.float32)
    offset = (location[0] * 1e-3, location[1] * 1e-3)
    start = float(np.hypot(*offset))

    lateral_zero, success_zero = _lateral_errors(env, zero, offset)
    lateral_analytic, success_analytic = _lateral_errors(env, analytic, offset)
    env.close()
    assert lateral_zero[0] == pytest.approx(start, abs=1e-4)
    assert lateral_analytic[0] == pytest.approx(start, abs=1e-4)
    late_zero = lateral_zero[-20:].mean()
    late_analytic = lateral_analytic[-20:].mean()
    assert not success_zero and late_zero >= 0.98 * start, (
        f"zero off-diagonals moved the peg: {start * 1e3:.2f} → {late_zero * 1e3:.2f} mm")
    assert success_analytic or late_analytic <= 0.9 * start, (
        f"analytic design: {start * 1e3:.2f} → min {lateral_analytic.min() * 1e3:.2f}, "
        f"last second {late_analytic * 1e3:.2f} mm (zero: {late_zero * 1e3:.2f} mm)")


def test_clearance_randomisation_rebuilds_the_hole():
    env = gym.make(ENV_ID, clearance_range_m=(20e-6, 60e-6), max_episode_s=1.0,
                   max_episode_steps=20)
    clearances = set()
    for seed in range(4):
        _, info = env.reset(seed=seed)
        assert 20e-6 <= info["clearance_m"] <= 60e-6
        assert env.unwrapped.loop.scene.clearance_m == info["clearance_m"]
        clearances.add(info["clearance_m"])
    assert len(clearances) == 4
    _, info = env.reset(seed=0, options={"clearance": 100e-6})
    assert info["clearance_m"] == 100e-6
    with pytest.raises(ValueError, match="clearance_m"):
        env.reset(seed=0, options={"clearance": -1e-6})
    obs, *_ = env.step(np.zeros(15, np.float32))
    assert np.all(np.isfinite(obs))
    env.close()


def test_a_diverging_simulation_ends_the_episode_with_a_flag(monkeypatch):
    """The integrator blowing up (forced: mj_step writes NaN into the state from the 30th call
    on) ends the episode with terminated and info["diverged"]; observations stay finite; the
    next reset is clean."""
    import mujoco

    import pih_gym.sim.plant as plant_module

    env = gym.make(ENV_ID, max_episode_s=1.0, max_episode_steps=20)
    env.reset(seed=0)
    calls = {"n": 0}
    real_step = mujoco.mj_step

    def exploding_step(model, data, nstep=1):
        real_step(model, data, nstep)
        calls["n"] += 1
        if calls["n"] >= 30:
            data.qvel[:] = np.nan

    monkeypatch.setattr(plant_module.mujoco, "mj_step", exploding_step)
    obs, reward, terminated, _, info = env.step(np.zeros(15, np.float32))
    assert terminated and info["diverged"] and info["failure"]
    assert np.all(np.isfinite(obs)) and np.isfinite(reward)
    assert np.all(np.isfinite(env.unwrapped.loop.plant.data.qvel))

    monkeypatch.setattr(plant_module.mujoco, "mj_step", real_step)
    obs, info = env.reset(seed=1)
    assert not info["diverged"] and np.all(np.isfinite(obs))
    obs, _, terminated, _, info = env.step(np.zeros(15, np.float32))
    assert not info["diverged"] and not terminated
    env.close()


def test_a_real_blow_up_ends_the_episode_with_a_flag_and_the_next_reset_is_clean():
    """Physics really diverging (no patching): a 200 ms physics and control step, almost no
    admittance damping and off-diagonals of 1e6 — the joints spin past 100 rad/s within a few
    steps. The episode ends terminated with info["diverged"], finite observation and reward, the
    warnings MuJoCo raised in info; a reset with the same env is clean."""
    from pih_gym.config import AdmittanceConfig, ControllerConfig, SceneConfig
    from pih_gym.envs.actions import ActionScaling
    from pih_gym.envs.config import PegInHoleConfig
    from pih_gym.envs.peg_in_hole import PegInHoleEnv

    ts = 0.2
    config = PegInHoleConfig(
        scene=SceneConfig(friction=0.1, timestep_s=ts),
        controller=ControllerConfig(sampling_time_s=ts, tare_ticks=1,
                                    admittance=AdmittanceConfig(damping=(1e-3,) * 6)),
        action=ActionScaling(translational_range=1e6, coupling_range=1e6, rotational_range=1e5),
        control_steps_per_action=1, max_episode_s=50 * ts, max_force_n=1e12,
        lost_distance_m=100.0)
    env = PegInHoleEnv(config)
    env.reset(seed=0)
    for i in range(50):
        action = np.full(env.action_space.shape, 1.0 if i % 2 else -1.0, np.float32)
        obs, reward, terminated, truncated, info = env.step(action)
        assert np.all(np.isfinite(obs)) and np.isfinite(reward)
        assert isinstance(info["mujoco_warnings"], dict)
        if terminated or truncated:
            break
    assert terminated and not truncated and info["diverged"] and info["failure"]
    assert np.all(np.isfinite(env.loop.plant.data.qpos))
    obs, info = env.reset(seed=1)
    assert not info["diverged"] and info["mujoco_warnings"] == {} and np.all(np.isfinite(obs))
    _, _, terminated, _, info = env.step(np.zeros(env.action_space.shape, np.float32))
    assert not info["diverged"]
    env.close()


def test_extreme_action_ranges_make_an_ill_conditioned_k_without_failing_the_step():
    """Off-diagonal ranges of 1e7 make K too ill-conditioned to invert: the step still works and
    reports an infinite hunting width (it crashed in np.linalg before)."""
    env = gym.make(ENV_ID, translational_range=1e7, coupling_range=1e7, rotational_range=1e6,
                   max_episode_s=1.0, max_episode_steps=20)
    env.reset(seed=0)
    obs, _, _, _, info = env.step(np.ones(15, np.float32))
    assert info["hunting_width_m"] == float("inf") and np.all(np.isfinite(obs))
    env.close()


def test_held_changed_and_externally_reset_actions_each_set_their_own_stiffness():
    """K and its info diagnostics are recomputed only when the action changes (a speed-up):
    whatever the history, the K in force is the current action's and the diagnostics are K's."""
    from pih_gym.envs.peg_in_hole import PegInHoleEnv

    env = PegInHoleEnv(action_mode="paper")
    env.reset(seed=0)
    scaling, cfg = env.config.action, env.config

    def check(action, info):
        k = scaling.to_stiffness(action)
        np.testing.assert_array_equal(env.loop.controller.stiffness, k)
        np.testing.assert_array_equal(info["stiffness"], k)
        np.testing.assert_array_equal(info["stiffness_eigenvalues"], np.diag(k))
        assert info["hunting_width_m"] == st.hunting_width_m(k, cfg.hunting_force_error_n,
                                                             cfg.scene.peg_radius_m)

    a, b = np.array([0.5, -0.25], np.float32), np.array([-1.0, 0.75], np.float32)
    for action in (a, a, b, b, a):
        info = env.step(action)[4]
        check(action, info)
    info["stiffness_eigenvalues"][:] = -1.0  # the caller's copy, not the env's cache
    check(a, env.step(a)[4])
    env.loop.controller.set_stiffness(scaling.to_stiffness(b))  # K changed behind the env
    check(a, env.step(a)[4])
    with pytest.raises(ValueError, match="NaN"):
        env.step(np.array([np.nan, 0.0], np.float32))
    check(a, env.step(a)[4])
    env.close()
