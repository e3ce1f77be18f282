"""The env's tools for gentle stiffness policies (issue "Gentle learned stiffness, round 2",
item 4), each a config option that is off by default: the residual action mode, the 1 kHz
filter / rate limit on K and the entry schedule (:mod:`pih_gym.control.stiffness_law`), the
observation options, fixed-horizon episodes with the uncapped convex force cost, and the
constraint costs the Lagrangian PPO charges.

Each option changes only what it says: runs of the same seed and actions with and without it
agree bit for bit on everything else.
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import pih_gym  # noqa: F401  (registers the envs)
from pih_gym import stiffness as st
from pih_gym.control.stiffness_law import StiffnessLaw
from pih_gym.envs import terms
from pih_gym.envs.actions import ActionScaling
from pih_gym.envs.config import PegInHoleConfig, RewardConfig
from pih_gym.envs.peg_in_hole import REWARD_TERMS
from pih_gym.policies import (
    baseline_policy,
    baseline_schedule,
    parse_baseline,
    policy_env_kwargs,
)

ENV_ID = "pih_gym/PegInHole-v0"
SHORT = {"max_episode_s": 1.5, "max_episode_steps": 30}
X_RY, Y_RX = (st.X, st.RY), (st.Y, st.RX)


def _make(**kwargs) -> gym.Env:
    return gym.make(ENV_ID, **{**SHORT, **kwargs})


def _run(env: gym.Env, actions, seed: int = 3, *, per_step=None):
    """Observations, rewards, infos (the reset's first) and, per step, ``per_step(env)``."""
    obs, info = env.reset(seed=seed)
    observations, rewards, infos, extra = [obs], [], [info], []
    for action in actions:
        obs, reward, terminated, truncated, info = env.step(action)
        observations.append(obs)
        rewards.append(reward)
        infos.append(info)
        if per_step is not None:
            extra.append(per_step(env))
        if terminated or truncated:
            break
    return observations, rewards, infos, extra


def _assert_same_infos(a, b, skip=()):
    assert len(a) == len(b)
    for ia, ib in zip(a, b, strict=True):
        assert ia.keys() == ib.keys()
        for key in ia:
            if key in skip:
                continue
            if ia[key] is None or ib[key] is None:
                assert ia[key] is ib[key], key
            else:
                np.testing.assert_array_equal(np.asarray(ia[key]), np.asarray(ib[key]),
                                              err_msg=key)


def _actions(size: int, n: int, seed: int) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-1.0, 1.0, (n, size)).astype(np.float32)


# ----------------------------------------------------------------------------- residual mode
def _residual_scaling(**kwargs) -> ActionScaling:
    design = st.analytic_design_for_peg(0.005, 0.010, 0.01002, 0.020, st.PAPER_DIAGONAL)
    return ActionScaling(mode="residual", **kwargs).with_residual_base(design)


def test_residual_action_changes_only_its_entries_within_their_bounds():
    scaling = _residual_scaling(residual_entries=("k_x_ry", "k_z_z", "k_y_rx"),
                                residual_bounds=(500.0, 100.0, 250.0))
    design = scaling.residual_design()
    assert scaling.size == 3
    np.testing.assert_array_equal(scaling.to_stiffness(np.zeros(3)), design)
    for action in ([1.0, -1.0, 0.5], [7.0, -3.0, -9.0], [-0.25, 0.0, 1.0]):
        k = scaling.to_stiffness(np.array(action))
        delta = k - design
        changed = np.zeros((6, 6), dtype=bool)
        for name in scaling.residual_entries:
            changed[st.entry_index(name)] = True
        assert np.all(delta[~changed] == 0.0)  # the others: the design's, bit for bit
        clipped = np.clip(action, -1.0, 1.0)
        expected = clipped * np.array(scaling.residual_bounds)
        got = [delta[st.entry_index(n)] for n in scaling.residual_entries]
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-9)
        assert np.all(np.abs(got) <= np.array(scaling.residual_bounds) + 1e-9)
        np.testing.assert_allclose(scaling.from_stiffness(k), clipped, atol=1e-12)


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"residual_entries": ("k_x_rq",), "residual_bounds": (1.0,)}, "unknown stiffness entry"),
    ({"residual_entries": ("k_x_ry", "k_x_ry"), "residual_bounds": (1.0, 1.0)}, "twice"),
    ({"residual_entries": ("k_x_ry",), "residual_bounds": (1.0, 2.0)}, "one bound per"),
    ({"residual_entries": ("k_x_ry",), "residual_bounds": (-1.0,)}, r"residual_bounds\[k_x_ry\]"),
    ({"residual_entries": ("k_z_z",), "residual_bounds": (5000.0,)}, "diagonal stays positive"),
    ({"residual_entries": "k_x_ry"}, "non-empty list"),
])
def test_bad_residual_config_is_refused_naming_it(kwargs, message):
    with pytest.raises(ValueError, match=message):
        _residual_scaling(**kwargs)


def test_residual_from_stiffness_refuses_other_entries_and_out_of_bounds():
    scaling = _residual_scaling()
    k = scaling.residual_design()
    k[st.Z, st.RX] += 1.0
    with pytest.raises(ValueError, match="differs from it elsewhere"):
        scaling.from_stiffness(k)
    k = scaling.residual_design()
    k[X_RY] += 2 * scaling.residual_bounds[0]
    with pytest.raises(ValueError, match="outside the residual bounds"):
        scaling.from_stiffness(k)
    with pytest.raises(ValueError, match="needs its K_design"):
        ActionScaling(mode="residual").to_stiffness(np.zeros(2))


def test_residual_env_applies_the_design_plus_the_bounded_residual():
    env = _make(action_mode="residual", residual_bounds=(400.0, 300.0))
    config = env.unwrapped.config
    design = st.analytic_design_for_peg(0.005, config.scene.peg_radius_m,
                                        config.scene.hole_radius_m, config.command_depth_m,
                                        config.action.diagonal)
    np.testing.assert_array_equal(config.action.residual_design(), design)
    assert env.action_space.shape == (2,)
    _, info = env.reset(seed=1)
    np.testing.assert_array_equal(info["stiffness"], design)  # action 0: the design
    env.step(np.array([2.0, -0.5], np.float32))
    k = env.unwrapped.loop.controller.stiffness
    expected = design.copy()
    expected[X_RY] += 400.0
    expected[Y_RX] -= 150.0
    np.testing.assert_array_equal(k, expected)
    env.close()


def test_residual_mode_with_action_zero_runs_the_analytic_design():
    """Residual action 0 is K_design: the same seed gives the episode of the paper-mode env
    holding the same K from its first step on, bit for bit (observations, rewards, every info
    entry; the reset's K differs, the paper mode's action 0 being the diagonal, but the
    admittance does not run during the tare)."""
    residual = _make(action_mode="residual")
    paper = _make(action_mode="paper")
    design = residual.unwrapped.config.action.residual_design()
    paper_action = paper.unwrapped.config.action.from_stiffness(design)  # float64
    np.testing.assert_array_equal(paper.unwrapped.config.action.to_stiffness(paper_action),
                                  design)
    a = _run(residual, np.zeros((30, 2)), seed=2)
    b = _run(paper, np.repeat(paper_action[None], 30, axis=0), seed=2)
    np.testing.assert_array_equal(np.array(a[0]), np.array(b[0]))
    assert a[1] == b[1]
    _assert_same_infos(a[2][1:], b[2][1:])
    _assert_same_infos(a[2][:1], b[2][:1],
                       skip=("stiffness", "stiffness_eigenvalues", "hunting_width_m"))
    residual.close()
    paper.close()


# ----------------------------------------------------------------------------- the 1 kHz law
def _stiffness_after_each_step(env):
    controller = env.unwrapped.loop.controller
    return controller.stiffness.copy()


def test_rate_limit_moves_only_the_entries_set_at_most_the_rate_per_tick():
    rate_per_s = 2.0
    env = _make(action_mode="paper", stiffness_filter={"k_max_rate_per_s": rate_per_s})
    config = env.unwrapped.config
    steps = config.control_steps_per_action
    per_tick = rate_per_s * config.controller.sampling_time_s * config.action.coupling_range
    _, info = env.reset(seed=4)
    k0 = info["stiffness"].copy()
    action = np.array([1.0, -0.6], np.float32)
    target = config.action.to_stiffness(action)
    history = []
    for _ in range(12):
        env.step(action)
        history.append(env.unwrapped.loop.controller.stiffness.copy())
    others = np.ones((6, 6), dtype=bool)
    others[X_RY] = others[Y_RX] = False
    for k in history:
        assert np.all(k[others] == k0[others])  # bit for bit
    # one agent step: `steps` ticks of at most per_tick each
    first = history[0]
    assert first[X_RY] - k0[X_RY] == pytest.approx(steps * per_tick, rel=1e-9)
    assert first[Y_RX] - k0[Y_RX] == pytest.approx(-steps * per_tick, rel=1e-9)
    previous = k0
    for k in history:
        assert np.all(np.abs(k - previous) <= steps * per_tick * (1 + 1e-9))
        previous = k
    # 5000 N/rad at 10 N/rad per tick: 500 ticks = 10 agent steps, then exactly the target
    np.testing.assert_array_equal(history[-1], target)
    assert env.unwrapped.loop.controller.stiffness_target[X_RY] == target[X_RY]
    env.close()


def test_first_order_filter_approaches_the_target_geometrically():
    tau = 0.05
    env = _make(action_mode="paper", stiffness_filter={"k_time_constant_s": tau})
    config = env.unwrapped.config
    ts, steps = config.controller.sampling_time_s, config.control_steps_per_action
    _, info = env.reset(seed=4)
    k0 = info["stiffness"].copy()
    target = config.action.to_stiffness(np.array([0.5, 0.5]))
    env.step(np.array([0.5, 0.5], np.float32))
    k = env.unwrapped.loop.controller.stiffness
    fraction = 1.0 - math.exp(-steps * ts / tau)
    np.testing.assert_allclose(k[X_RY], k0[X_RY] + fraction * (target[X_RY] - k0[X_RY]),
                               rtol=1e-9)
    others = np.ones((6, 6), dtype=bool)
    others[X_RY] = others[Y_RX] = False
    assert np.all(k[others] == k0[others])
    env.close()


@pytest.mark.parametrize("law", [{"stiffness_filter": {"k_max_rate_per_s": 2.0}},
                                 {"stiffness_filter": {"k_time_constant_s": 0.02}}])
def test_a_filter_whose_target_never_changes_changes_nothing(law):
    """Holding the reset's K, a filtered env runs the unfiltered episode bit for bit."""
    actions = np.zeros((30, 15), np.float32)
    a = _run(_make(), actions, seed=5)
    b = _run(_make(**law), actions, seed=5)
    np.testing.assert_array_equal(np.array(a[0]), np.array(b[0]))
    assert a[1] == b[1]
    _assert_same_infos(a[2], b[2])


def test_bad_filter_and_law_values_are_refused():
    with pytest.raises(ValueError, match="k_max_rate_per_s"):
        _make(stiffness_filter={"k_max_rate_per_s": 0.0})
    with pytest.raises(ValueError, match="k_time_constant_s"):
        _make(stiffness_filter={"k_time_constant_s": -1.0})
    with pytest.raises(ValueError, match="filter_alpha"):
        StiffnessLaw(filter_alpha=0.0)
    with pytest.raises(ValueError, match="rate must be"):
        StiffnessLaw(rate=-np.ones((6, 6)))
    assert not StiffnessLaw().active


# ----------------------------------------------------------------------------- schedule
def test_scheduled_scale_arithmetic():
    wrench = np.array([0.0, 0.0, 20.0, 0.06, -0.08, 0.0])  # |τ_xy| = 0.1 N·m, lever 5 mm
    assert st.contact_lever_m(wrench, 2.0) == pytest.approx(0.005)
    assert math.isnan(st.contact_lever_m(np.array([0, 0, 1.0, 0.1, 0, 0]), 2.0))
    assert st.scheduled_scale(wrench, 0.004, 2.0, 0.1, 1.0) == pytest.approx(0.8)
    assert st.scheduled_scale(wrench, 0.008, 2.0, 0.1, 1.0) == 1.0  # capped at scale_max
    assert st.scheduled_scale(wrench, 0.0001, 2.0, 0.1, 1.0) == 0.1  # floored
    assert st.scheduled_scale(np.zeros(6), 0.004, 2.0, 0.1, 1.0, previous=0.7) == 0.7
    k = np.diag(st.PAPER_DIAGONAL).astype(float)
    k[X_RY], k[Y_RX] = -2000.0, 2000.0
    out = st.scheduled_stiffness(k, ("k_x_ry",), 0.5)
    assert out[X_RY] == -1000.0 and out[Y_RX] == 2000.0
    lever, low, high = st.schedule_scale_bounds(0.005, 0.010, 0.01002)
    assert lever == pytest.approx(st.centre_of_pressure_distance(0.005, 0.010, 0.01002))
    assert low == pytest.approx(lever / 0.010) and high == 1.0
    with pytest.raises(ValueError, match="below the schedule's floor"):
        st.schedule_scale_bounds(0.005, 0.010, 0.01002, scale_max=0.1)


def test_analytic_scheduled_parses_and_names_its_env():
    assert parse_baseline("analytic:scheduled") == ("analytic", {})
    assert parse_baseline("analytic:scheduled,delta_set_mm=6") == (
        "analytic", {"delta_set_m": pytest.approx(0.006)})
    assert baseline_schedule("analytic") is None
    assert baseline_schedule("analytic:scheduled,lever_mm=8.9,scale_max=1.5") == {
        "scheduled": True, "schedule_lever_m": pytest.approx(0.0089), "schedule_scale_max": 1.5}
    assert baseline_schedule("analytic:scheduled,delta_set_mm=6")["schedule_delta_set_m"] == \
        pytest.approx(0.006)
    # Without delta_set_mm the schedule holds the env's own design δ_set: 5 mm on v0 and v1.
    v1 = PegInHoleConfig().with_overrides(stiffness_schedule={"scheduled": True})
    assert v1.stiffness_schedule.schedule_delta_set_m is None
    assert v1.design_delta_set_m == 0.005
    kwargs = policy_env_kwargs("analytic:scheduled")
    assert kwargs["stiffness_schedule"]["scheduled"] is True
    with pytest.raises(ValueError, match="gives scheduled twice"):
        parse_baseline("analytic:scheduled,scheduled")
    with pytest.raises(ValueError, match="lever_mm"):
        parse_baseline("analytic:lever_mm=8")  # a schedule parameter without the schedule
    with pytest.raises(ValueError, match="runs with the controller's stiffness schedule"):
        baseline_policy("analytic:scheduled", PegInHoleConfig(action=ActionScaling("paper")))


def test_schedule_scales_only_its_entries_by_the_measured_lever():
    """In contact the applied cross terms are the design's times s = clip(l_set / l̂), l̂ the
    controller's |τ_xy| / f_z of the tick; the other entries stay the design's, bit for bit;
    before contact s = 1 and the run is the unscheduled design's."""
    name = "analytic:scheduled"
    env = gym.make(ENV_ID, **{**SHORT, **policy_env_kwargs(name)})
    policy = baseline_policy(name, env.unwrapped.config)
    controller = env.unwrapped.loop.controller
    obs, _ = env.reset(seed=6)
    action, _ = policy.predict(obs)
    design = env.unwrapped.config.action.to_stiffness(action)
    scales = []
    for _ in range(30):
        obs, _, terminated, truncated, _ = env.step(action)
        k, s = controller.stiffness, controller.schedule_scale
        scales.append(s)
        others = np.ones((6, 6), dtype=bool)
        others[X_RY] = others[Y_RX] = False
        assert np.all(k[others] == design[others])
        np.testing.assert_allclose([k[X_RY], k[Y_RX]], [s * design[X_RY], s * design[Y_RX]],
                                   rtol=1e-12)
        lever = controller.lever_estimate_m
        if not math.isnan(lever) and controller.wrench[2] >= 2.0:  # this tick in contact
            law = env.unwrapped.stiffness_law()
            assert s == pytest.approx(min(max(law.lever_set_m / lever, law.scale_min),
                                          law.scale_max))
        if terminated or truncated:
            break
    assert scales[0] == 1.0  # the first step is before contact
    assert min(scales) < 1.0  # the simulated lever (~9 mm) exceeds l(5 mm) = 5.45 mm
    env.close()


# ----------------------------------------------------------------------------- observations
@pytest.mark.parametrize("flags", [{"observe_step_wrench": True},
                                   {"observe_previous_action": True},
                                   {"frame_stack": 3},
                                   {"observe_step_wrench": True, "observe_previous_action": True,
                                    "frame_stack": 2}])
def test_observation_options_append_only_what_they_say(flags):
    actions = _actions(15, 30, seed=8)
    base = _run(_make(), actions, seed=9)
    env = _make(**flags)
    stack = flags.get("frame_stack", 1)
    frame = 12 + 12 * flags.get("observe_step_wrench", False) + \
        15 * flags.get("observe_previous_action", False)
    assert env.observation_space.shape == (frame * stack,)

    def step_stats(e):
        return e.unwrapped._step_wrench

    run = _run(env, actions, seed=9, per_step=step_stats)
    assert run[1] == base[1]  # rewards, bit for bit
    _assert_same_infos(run[2], base[2])
    frames = [np.asarray(obs).reshape(stack, frame) for obs in run[0]]
    for t, obs in enumerate(frames):
        assert env.observation_space.contains(run[0][t])
        for j in range(stack):  # oldest first; before the reset's frame, the reset's
            source = max(0, t - (stack - 1 - j))
            np.testing.assert_array_equal(obs[j, :12], base[0][source][:12])
        newest = obs[-1]
        cursor = 12
        if flags.get("observe_step_wrench"):
            if t == 0:
                assert np.all(newest[12:24] == 0.0)
            else:
                mean, peak = run[3][t - 1]
                assert np.all(np.abs(mean) <= np.abs(peak) + 1e-12)
                assert np.any(peak != 0.0)
            cursor = 24
        if flags.get("observe_previous_action"):
            previous = np.zeros(15) if t == 0 else np.clip(actions[t - 1], -1, 1)
            np.testing.assert_array_equal(newest[cursor:cursor + 15],
                                          previous.astype(np.float32))
    env.close()


def test_step_wrench_is_the_mean_and_peak_over_the_ticks():
    """The step's mean wrench lies within the per-component peaks, and the step's largest
    |f| is no more than the norm of the per-component peaks of f."""
    env = _make(observe_step_wrench=True)
    env.reset(seed=10)
    for _ in range(25):
        _, _, terminated, truncated, info = env.step(np.zeros(15, np.float32))
        mean, peak = env.unwrapped._step_wrench
        assert np.all(np.abs(mean) <= np.abs(peak) + 1e-12)
        assert info["step_peak_force_n"] <= np.linalg.norm(peak[:3]) + 1e-9
        assert info["step_mean_force_n"] <= info["step_peak_force_n"] + 1e-12
        if terminated or truncated:
            break
    env.close()


def test_bad_observation_options_are_refused():
    with pytest.raises(ValueError, match="frame_stack"):
        _make(frame_stack=0)
    with pytest.raises(ValueError, match="observe_previous_action"):
        _make(observe_previous_action="yes")


# ----------------------------------------------------------------------------- fixed horizon
def _failing(**kwargs):
    """A huge cross term drives the peg into the plate (tests/test_env.py's failure case)."""
    env = gym.make(ENV_ID, max_episode_s=3.0, max_episode_steps=60, reward_failure=7.0,
                   coupling_range=5e4, **kwargs)
    action = np.zeros(15, np.float32)
    action[2] = 1.0
    action[[3, 4, 5, 6, 7, 8]] = 1.0
    return env, np.repeat(action[None], 60, axis=0)


def test_fixed_horizon_episodes_go_on_after_a_failure_charged_once():
    env, actions = _failing()
    ended = _run(env, actions, seed=0)
    assert ended[2][-1]["failure"] and len(ended[1]) < 60
    env, actions = _failing(end_on_failure=False, force_budget_n=60.0,
                            reward={"force_convex": 2.0})
    run = _run(env, actions, seed=0)
    infos = run[2][1:]
    assert len(infos) == 60 or infos[-1]["is_success"] or infos[-1]["diverged"]
    assert len(infos) > len(ended[1])
    failures = [i["reward_failure"] for i in infos]
    assert sum(f != 0.0 for f in failures) == 1 and -7.0 in failures
    # the steps up to the failure are the default env's, bit for bit (same seed, same actions)
    n = len(ended[1])
    np.testing.assert_array_equal(np.array(run[0][:n + 1]), np.array(ended[0]))
    w = env.unwrapped.config.reward
    for reward, info in zip(run[1], infos, strict=True):
        expected = -w.force_convex * max(0.0, info["step_peak_force_n"] - 60.0) ** 2 / 60.0 ** 2
        assert info["reward_force_convex"] == pytest.approx(expected, rel=1e-12, abs=1e-15)
        total = sum(info[f"reward_{t}"] for t in (*REWARD_TERMS, "force_convex"))
        assert reward == pytest.approx(total, rel=1e-12, abs=1e-12)
    assert min(i["reward_force_convex"] for i in infos) < 0.0
    env.close()


def test_convex_force_cost_needs_a_scale():
    with pytest.raises(ValueError, match="force_convex_scale_n=None"):
        _make(reward={"force_convex": 1.0})
    with pytest.raises(ValueError, match="force_convex_power"):
        RewardConfig(force_convex_power=0.5)


# ----------------------------------------------------------------------------- terms, costs
def test_reward_term_functions():
    reward = RewardConfig()
    assert terms.progress(0.01, 0.004) == pytest.approx(0.006)
    assert terms.success_bonus(True, False) == 1.0 and terms.success_bonus(True, True) == 0.0
    assert terms.force_excess(130.0, 100.0) == 30.0 and terms.force_excess(90.0, 100.0) == 0.0
    assert terms.failure_penalty(True, False) == 1.0 and terms.failure_penalty(True, True) == 0.0
    assert terms.convex_force_cost(300.0, 100.0, 2.0) == 4.0
    assert terms.convex_force_cost(600.0, 100.0, 2.0) == 25.0  # uncapped
    assert terms.convex_force_cost(80.0, 100.0, 2.0) == 0.0
    with pytest.raises(ValueError, match="scale_n"):
        terms.convex_force_cost(80.0, 0.0, 2.0)
    assert terms.budget_excess(150.0, None, reward) == 0.0
    assert terms.budget_excess(150.0, 100.0, reward) == reward.budget_charge(0.5)


def test_constraint_costs_sum_to_the_episode_indicator_and_excess():
    budget = 100.0
    peaks = [20.0, 80.0, 130.0, 90.0, 170.0, 60.0]
    maximum, crossings, excess = 0.0, 0.0, 0.0
    for peak in peaks:
        now = max(maximum, peak)
        crossings += terms.first_crossing(maximum, now, budget)
        excess += terms.excess_growth(maximum, now, budget)
        maximum = now
    assert crossings == 1.0
    assert excess == pytest.approx((170.0 - budget) / budget)
    assert terms.first_crossing(0.0, 500.0, None) == 0.0


def test_env_reports_the_constraint_costs():
    env = _make(force_budget_n=10.0)
    _, _, infos, _ = _run(env, np.zeros((30, 15), np.float32), seed=11)
    costs = [i["cost_peak_over_budget"] for i in infos[1:]]
    peak = max(i["step_peak_force_n"] for i in infos[1:])
    assert sum(costs) == (1.0 if peak > 10.0 else 0.0)
    assert sum(i["cost_budget_excess"] for i in infos[1:]) == pytest.approx(
        max(0.0, peak - 10.0) / 10.0)
    env.close()


# ----------------------------------------------------------------------------- interface
def test_a_policy_interface_names_the_options_only_when_set():
    from pih_gym.training.config import RESIDUAL_INTERFACE_KEYS
    from pih_gym.training.config import policy_env_kwargs as iface

    default = iface(ENV_ID, {})
    assert not set(RESIDUAL_INTERFACE_KEYS) & set(default)
    for key in ("observe_step_wrench", "observe_previous_action", "frame_stack",
                "stiffness_filter", "stiffness_schedule"):
        assert key not in default
    kwargs = iface(ENV_ID, {"action_mode": "residual", "observe_step_wrench": True,
                            "frame_stack": 4, "stiffness_filter": {"k_max_rate_per_s": 2.0}})
    assert kwargs["action_mode"] == "residual" and len(kwargs["residual_base"]) == 36
    assert kwargs["observe_step_wrench"] is True and kwargs["frame_stack"] == 4
    assert kwargs["stiffness_filter"] == {"k_time_constant_s": 0.0, "k_max_rate_per_s": 2.0}
    env = gym.make(ENV_ID, **kwargs)  # the interface makes the env it describes
    assert env.observation_space.shape == ((12 + 12) * 4,)
    assert env.unwrapped.config.stiffness_filter.k_max_rate_per_s == 2.0
    env.close()
