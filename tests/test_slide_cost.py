"""The ``slide`` reward term: the tip's lateral travel in contact beyond an allowed speed."""

import numpy as np
import pytest

from pih_gym.envs.peg_in_hole import PegInHoleEnv
from pih_gym.loop import TickStats
from pih_gym.policies import baseline_policy

SHORT = {"max_episode_s": 1.0}


def _stats(peak: float) -> TickStats:
    return TickStats(np.array([peak]), np.array([5.0]), np.array([False]))


class _TipAt:
    """Stands in for the env's measured tip pose: the tip at the given horizontal positions
    [m], one per call."""

    def __init__(self, positions):
        self.positions = iter(positions)

    def __call__(self):
        x, y = next(self.positions)
        return np.array([x, y, 0.0]), np.eye(3)


def _env_at(positions, **kwargs) -> PegInHoleEnv:
    """An env reset with the slide term on, whose measured tip then goes through
    ``positions`` (the first is where the reset leaves it; the observation is stubbed, so
    only the slide term reads the tip)."""
    env = PegInHoleEnv(**{"reward_slide": 1000.0, "reward_slide_speed_m_s": 0.005, **kwargs},
                       **SHORT)
    env.reset(seed=0)
    _place_tip(env, positions)
    return env


def _place_tip(env: PegInHoleEnv, positions) -> None:
    observation = env._observation()
    env._observation = lambda: observation
    env._slide_from = np.array(positions[0])  # as the reset measured it
    env._tip_pose = _TipAt(positions[1:])


def test_the_slide_term_charges_the_travel_in_contact_beyond_the_allowed_speed():
    # dt = 0.05 s: 5 mm/s allows 0.25 mm per step; 1000 per metre beyond it
    positions = [(0.0, 0.0), (0.002, 0.0), (0.002, 0.0002), (0.005, 0.0042), (0.005, 0.0052)]
    env = _env_at(positions)
    peaks = (20.0, 20.0, 3.0, 20.0)  # the third step is out of contact (≤ 5 N)
    terms = [env.finish_step(_stats(peak))[4]["reward_slide"] for peak in peaks]
    # 2 mm in contact → 1.75; 0.2 mm → within the allowance; 5 mm out of contact → 0 (but the
    # position moves on); 1 mm in contact → 0.75
    assert terms == pytest.approx([-1.75, 0.0, 0.0, -0.75])


def test_the_slide_term_is_bounded_per_episode_and_the_bound_resets():
    positions = [(0.0, 0.0), (0.01, 0.0), (0.02, 0.0), (0.03, 0.0)]
    env = _env_at(positions, reward_slide_bound=12.0)
    terms = [env.finish_step(_stats(50.0))[4]["reward_slide"] for _ in range(3)]
    assert terms == pytest.approx([-9.75, -2.25, 0.0])  # 9.75 each, up to 12 in all
    del env._tip_pose, env._observation  # the env's own again for its reset
    env.reset(seed=0)
    _place_tip(env, [(0.0, 0.0), (0.01, 0.0)])
    assert env.finish_step(_stats(50.0))[4]["reward_slide"] == pytest.approx(-9.75)


def test_the_slide_term_is_off_by_default_and_then_never_reads_the_tip():
    env = PegInHoleEnv(**SHORT)
    env.reset(seed=0)
    observation = env._observation()

    def no_tip():
        raise AssertionError("the slide term read the tip while off")

    env._tip_pose = no_tip
    env._observation = lambda: observation
    assert env.finish_step(_stats(500.0))[4]["reward_slide"] == 0.0


@pytest.mark.parametrize("name, value", [("reward_slide", -1.0),
                                         ("reward_slide_speed_m_s", -0.001),
                                         ("reward_slide_bound", float("nan"))])
def test_a_bad_slide_setting_is_refused_by_name(name, value):
    with pytest.raises(ValueError, match=name.removeprefix("reward_")):
        PegInHoleEnv(**{name: value})


def test_in_a_real_episode_the_charge_is_the_measured_travel_beyond_the_allowance():
    """The analytic design from 5 mm off the hole: the approach in free space pays nothing,
    every charged step pays 1000 × (travel − 0.05 mm) (1 mm/s over 50 ms), the travel read
    from the observation's tip position (what the robot computes from its joints), and no step
    within the allowance pays."""
    env = PegInHoleEnv(reward_slide=1000.0, reward_slide_speed_m_s=0.001, max_episode_s=4.0)
    policy = baseline_policy("analytic", env.config)
    observation, _ = env.reset(seed=3, options={"hole_offset": (0.005, 0.0)})
    allowance = 0.001 * env.config.agent_period_s
    charges, travels, forces = [], [], []
    done = False
    while not done:
        previous = observation[6:8] * 0.01
        observation, _, terminated, truncated, info = env.step(policy.predict(observation)[0])
        charges.append(-info["reward_slide"])
        travels.append(float(np.linalg.norm(observation[6:8] * 0.01 - previous)))
        forces.append(float(np.linalg.norm(observation[:3] * 10.0)))
        done = terminated or truncated
    charges, travels = np.array(charges), np.array(travels)
    free = np.array(forces) < 1.0
    assert free[:4].all() and np.all(charges[free] == 0.0)  # the first steps: no contact yet
    charged = charges > 0
    assert charged.sum() >= 3  # the designed cross term slides the tip toward the hole
    assert charges[charged] == pytest.approx(1000.0 * (travels[charged] - allowance),
                                             abs=1e-4)  # float32 observation
    assert np.all(charges[travels < allowance - 1e-6] == 0.0)
    assert (travels < allowance - 1e-6).sum() >= 3  # the check above is not empty
