"""The force budget F_max: its reward term, its stop, its observation and its draw."""

import gymnasium as gym
import numpy as np
import pytest

import pih_gym  # noqa: F401  (registers the ids)
from pih_gym.envs.config import PegInHoleConfig
from pih_gym.envs.peg_in_hole import FORCE_BUDGET_SCALE_N, PegInHoleEnv
from pih_gym.loop import TickStats

SHORT = {"max_episode_s": 1.0}


def _stats(peak: float, mean: float = 5.0) -> TickStats:
    return TickStats(np.array([peak]), np.array([mean]), np.array([False]))


@pytest.mark.parametrize("peak, term, over", [(60.0, 0.0, 0), (120.0, 0.0, 0),
                                               (132.0, -2.0, 1), (216.0, -16.0, 1)])
def test_the_budget_term_is_zero_up_to_f_max_and_the_relative_excess_beyond(peak, term, over):
    """The first step after a reset: the episode's peak is the step's."""
    env = PegInHoleEnv(force_budget_n=120.0, **SHORT)
    env.reset(seed=0)
    _, _, terminated, _, info = env.finish_step(_stats(peak))
    assert info["reward_budget"] == pytest.approx(term)  # weight 20 x (peak - 120) / 120
    assert info["over_budget_steps"] == over and info["force_budget_n"] == 120.0
    assert not terminated and not info["failure"]  # a cost, not a stop, by default
    env.reset(seed=0)  # the count is per episode
    assert env.finish_step(_stats(10.0))[4]["over_budget_steps"] == 0


def test_an_episode_pays_once_for_its_highest_peak_not_for_each_step_near_it():
    env = PegInHoleEnv(force_budget_n=120.0, **SHORT)
    env.reset(seed=0)
    terms = [env.finish_step(_stats(peak))[4]["reward_budget"]
             for peak in (132.0, 132.0, 100.0, 144.0, 138.0)]
    assert terms == pytest.approx([-2.0, 0.0, 0.0, -2.0, 0.0])  # 20 x (144 - 120) / 120 in all
    assert env.finish_step(_stats(60.0))[4]["over_budget_steps"] == 4


def test_the_budget_term_is_capped_per_episode():
    env = PegInHoleEnv(force_budget_n=100.0, reward_budget_excess_cap=0.5, **SHORT)
    env.reset(seed=0)
    terms = [env.finish_step(_stats(peak))[4]["reward_budget"] for peak in (120.0, 400.0, 900.0)]
    assert terms == pytest.approx([-4.0, -6.0, 0.0])  # 20 x 0.5 in all: the cap
    default = PegInHoleEnv(force_budget_n=100.0, **SHORT)
    default.reset(seed=0)
    assert default.finish_step(_stats(5000.0))[4]["reward_budget"] == pytest.approx(-20.0)


def test_the_saturating_budget_term_keeps_growing_and_stays_under_its_bound():
    env = PegInHoleEnv(force_budget_n=100.0, reward_budget_excess_shape="saturating",
                       reward_budget_excess_cap=1.25, **SHORT)
    env.reset(seed=0)
    peaks = (100.0, 110.0, 200.0, 400.0, 2000.0, 1e6)
    total = np.cumsum([env.finish_step(_stats(peak))[4]["reward_budget"] for peak in peaks])
    # 20 x 1.25 e / (1.25 + e): e = 0.1 -> 1.85 (the capped slope, 2, at F_max), 1 -> 11.1,
    # 3 -> 17.6, 19 -> 23.5, and below 20 x 1.25 = 25 whatever the peak
    assert total == pytest.approx([0.0, -1.852, -11.111, -17.647, -23.457, -24.997], abs=2e-3)
    assert total[-1] > -25.0
    capped = PegInHoleEnv(force_budget_n=100.0, reward_budget_excess_cap=1.25, **SHORT)
    capped.reset(seed=0)
    assert [capped.finish_step(_stats(peak))[4]["reward_budget"] for peak in (400.0, 2000.0)] \
        == pytest.approx([-25.0, 0.0])  # the default shape: a 2 kN peak costs as 400 N does


def test_the_over_budget_term_charges_every_step_over_the_budget_up_to_its_bound():
    env = PegInHoleEnv(force_budget_n=100.0, reward_over_budget=5.0,
                       reward_over_budget_bound=12.0, **SHORT)
    env.reset(seed=0)
    infos = [env.finish_step(_stats(peak))[4] for peak in (90.0, 200.0, 80.0, 200.0, 150.0,
                                                           300.0, 200.0)]
    # 5 x min(1, e) per step over 100 N (the default capped shape): 0, 5, 0, 5 (the same peak
    # again: the budget term pays nothing for it), 2.5 of which the bound 12 leaves 2, then 0
    assert [i["reward_over_budget"] for i in infos] == pytest.approx(
        [0.0, -5.0, 0.0, -5.0, -2.0, 0.0, 0.0])
    assert [i["reward_budget"] for i in infos] == pytest.approx(
        [0.0, -20.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    env.reset(seed=0)  # the bound is per episode
    assert env.finish_step(_stats(200.0))[4]["reward_over_budget"] == pytest.approx(-5.0)
    off = PegInHoleEnv(force_budget_n=100.0, **SHORT)  # the default: off
    off.reset(seed=0)
    assert off.finish_step(_stats(5000.0))[4]["reward_over_budget"] == 0.0


def test_without_a_budget_the_term_is_zero_and_the_info_says_none():
    env = PegInHoleEnv(reward_over_budget=5.0, **SHORT)
    env.reset(seed=0)
    info = env.finish_step(_stats(5000.0, mean=50.0))[4]
    assert info["reward_budget"] == 0.0 and info["force_budget_n"] is None
    assert info["reward_over_budget"] == 0.0
    assert info["over_budget_steps"] == 0


def test_stop_over_budget_ends_the_episode_as_a_failure():
    env = PegInHoleEnv(force_budget_n=100.0, stop_over_budget=True, **SHORT)
    env.reset(seed=0)
    assert not env.finish_step(_stats(100.0))[2]
    _, _, terminated, _, info = env.finish_step(_stats(100.5))
    assert terminated and info["failure"] and info["reward_failure"] == -10.0
    assert info["reward_budget"] == pytest.approx(-20.0 * 0.005)


def test_observing_the_budget_appends_it_and_changes_nothing_else():
    plain = gym.make("pih_gym/PegInHole-v0", force_budget_n=150.0, **SHORT)
    seen = gym.make("pih_gym/PegInHole-v0", force_budget_n=150.0, observe_force_budget=True,
                    **SHORT)
    assert seen.observation_space.shape == (plain.observation_space.shape[0] + 1,)
    a, _ = plain.reset(seed=3)
    b, _ = seen.reset(seed=3)
    np.testing.assert_array_equal(b[:-1], a)
    assert b[-1] == pytest.approx(150.0 / FORCE_BUDGET_SCALE_N)
    action = np.full(plain.action_space.shape, 0.3, np.float32)
    for _ in range(5):
        a, ra, *_ = plain.step(action)
        b, rb, *_ = seen.step(action)
        np.testing.assert_array_equal(b[:-1], a)
        assert ra == rb and b[-1] == pytest.approx(1.5)
    # a reset option sets one episode's budget, and the observation follows it
    b, info = seen.reset(seed=3, options={"force_budget_n": 60.0})
    assert b[-1] == pytest.approx(0.6) and info["force_budget_n"] == 60.0
    assert seen.reset(seed=3)[0][-1] == pytest.approx(1.5)


def test_a_budget_range_draws_one_budget_per_episode_after_the_other_draws():
    fixed = PegInHoleEnv(force_budget_n=150.0, **SHORT)
    drawn = PegInHoleEnv(force_budget_n=150.0, force_budget_range_n=(50.0, 300.0), **SHORT)
    budgets = []
    for seed in range(6):
        _, info_fixed = fixed.reset(seed=seed)
        _, info = drawn.reset(seed=seed)
        np.testing.assert_array_equal(info["hole_offset_m"], info_fixed["hole_offset_m"])
        budgets.append(info["force_budget_n"])
    assert all(50.0 <= b <= 300.0 for b in budgets) and len(set(budgets)) == 6
    assert drawn.reset(seed=2)[1]["force_budget_n"] == budgets[2]  # seeded


@pytest.mark.parametrize("kwargs, message", [
    ({"force_budget_n": -5.0}, r"force_budget_n must be > 0, got -5\.0"),
    ({"observe_force_budget": True}, r"observe_force_budget needs a force budget"),
    ({"stop_over_budget": True, "force_budget_range_n": (10.0, 20.0)},
     r"stop_over_budget, randomization\.force_budget_range_n needs a force budget"),
    ({"force_budget_n": 100.0, "force_budget_range_n": (200.0, 100.0)},
     r"force_budget_range_n"),
    ({"force_budget_n": 100.0, "force_budget_range_n": (0.0, 100.0)},
     r"force_budget_range_n must be > 0, got 0\.0"),
    ({"force_budget_n": 100.0, "reward_budget_excess_shape": "linear"},
     r"budget_excess_shape must be one of capped, saturating, got 'linear'"),
])
def test_a_bad_budget_config_is_refused_by_name(kwargs, message):
    with pytest.raises(ValueError, match=message):
        PegInHoleConfig.from_kwargs(**kwargs)


@pytest.mark.parametrize("value", [0.0, -1.0, float("nan"), "lots"])
def test_a_bad_budget_reset_option_is_refused_by_name(value):
    env = PegInHoleEnv(force_budget_n=100.0, **SHORT)
    with pytest.raises(ValueError, match="force_budget_n must be a finite number > 0"):
        env.reset(seed=0, options={"force_budget_n": value})
    observed = PegInHoleEnv(force_budget_n=100.0, observe_force_budget=True, **SHORT)
    with pytest.raises(ValueError, match="an episode needs one"):
        observed.reset(seed=0, options={"force_budget_n": None})


def test_the_policy_interface_carries_the_flag_and_the_nominal_budget_only_when_observed():
    from pih_gym.training.config import interface_mismatch, policy_interface

    env_id = "pih_gym/PegInHole-v0"
    plain = policy_interface(env_id, {"force_budget_n": 150.0})
    assert "observe_force_budget" not in plain and "force_budget_n" not in plain
    assert plain == policy_interface(env_id, {})  # models saved before the budget match
    seen = policy_interface(env_id, {"force_budget_n": 150.0, "observe_force_budget": True})
    assert seen["observe_force_budget"] is True and seen["force_budget_n"] == 150.0
    # another budget is an evaluation condition, not another interface
    interface_mismatch(seen, policy_interface(env_id, {"force_budget_n": 80.0,
                                                       "observe_force_budget": True}), "model")
    with pytest.raises(ValueError, match="differs in: observe_force_budget"):
        interface_mismatch(seen, plain, "model")
