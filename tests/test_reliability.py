"""Reliability: random and extreme actions keep observations finite and in bounds, same seed
gives bitwise-identical trajectories across processes, the env pickles and runs under spawned
vector envs, and a short soak of hundreds of episodes crashes nothing and leaks no memory."""

from __future__ import annotations

import pickle
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as hs

import pih_gym  # noqa: F401  (registers the ids)
from pih_gym.envs.actions import ACTION_MODES
from pih_gym.envs.peg_in_hole import OBS_CLIP
from pih_gym.soak import BLOWUP_FORCE_N, EPISODE_KINDS, blew_up, episode_kind, soak

ENV_ID = "pih_gym/PegInHole-v0"
#: The module form imports pih_gym in a spawned worker before making the env (README).
SPAWN_ID = "pih_gym:pih_gym/PegInHole-v0"
SHORT = {"max_episode_s": 1.0, "max_episode_steps": 20}
_ENVS: dict[str, gym.Env] = {}


def _env(mode: str) -> gym.Env:
    """One env per action mode for the whole module (building one takes ~0.1 s)."""
    if mode not in _ENVS:
        _ENVS[mode] = gym.make(ENV_ID, action_mode=mode, observe_velocity=True,
                               observe_stiffness=True, **SHORT)
    return _ENVS[mode]


def _actions(size: int):
    """Finite actions far out of range, exact extremes, and corners of the action box."""
    value = hs.one_of(hs.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False),
                      hs.sampled_from([-1.0, 1.0, 0.0, -1e30, 1e30]))
    return hs.lists(hs.lists(value, min_size=size, max_size=size), min_size=1, max_size=4)


@pytest.mark.parametrize("mode", ACTION_MODES)
def test_random_and_extreme_actions_keep_observations_finite_and_bounded(mode):
    env = _env(mode)
    size = env.action_space.shape[0]

    @settings(max_examples=12, deadline=None, derandomize=True,
              suppress_health_check=[HealthCheck.too_slow])
    @given(actions=_actions(size), seed=hs.integers(0, 2**31 - 1),
           steps=hs.integers(1, 20))
    def check(actions, seed, steps):
        obs, _ = env.reset(seed=seed)
        assert env.observation_space.contains(obs)
        for i in range(steps):
            obs, reward, terminated, truncated, info = env.step(
                np.asarray(actions[i % len(actions)], dtype=np.float32))
            assert np.all(np.isfinite(obs)) and np.all(np.abs(obs) <= OBS_CLIP)
            assert env.observation_space.contains(obs)
            assert np.isfinite(reward)
            k = info["stiffness"]  # the clipped action: its diagonal is the mode's, K finite
            assert np.all(np.isfinite(k)) and np.all(np.diag(k) > 0)
            if terminated or truncated:
                break

    check()


# ----------------------------------------------------------------------------- reproducibility
EPISODE = """
import hashlib, sys
import gymnasium as gym, numpy as np
import pih_gym
seed, mode = int(sys.argv[1]), sys.argv[2]
env = gym.make("pih_gym/PegInHole-v0", action_mode=mode, max_episode_s=1.0,
               max_episode_steps=20)
digest = hashlib.sha256()
obs, _ = env.reset(seed=seed)
digest.update(obs.tobytes())
rng = np.random.default_rng(seed)
for _ in range(20):
    obs, reward, terminated, truncated, info = env.step(
        rng.uniform(-1, 1, env.action_space.shape).astype(np.float32))
    digest.update(obs.tobytes()); digest.update(np.float64(reward).tobytes())
    digest.update(info["hole_offset_m"].tobytes())
    if terminated or truncated:
        break
print(digest.hexdigest())
"""


def _digest_in_subprocess(seed: int, mode: str) -> str:
    out = subprocess.run([sys.executable, "-c", EPISODE, str(seed), mode], check=True,
                         capture_output=True, text=True, timeout=120)
    return out.stdout.strip().splitlines()[-1]


@pytest.mark.slow  # fresh interpreters
def test_same_seed_is_bitwise_identical_across_processes():
    """Two fresh interpreters and this one replay a seeded episode byte for byte (observations,
    rewards, hole offset); another seed differs."""
    first = _digest_in_subprocess(7, "offdiag")
    assert len(first) == 64
    assert _digest_in_subprocess(7, "offdiag") == first
    namespace: dict = {}
    stdout = sys.stdout
    try:
        import io

        sys.stdout = buffer = io.StringIO()
        sys.argv, argv = ["-c", "7", "offdiag"], sys.argv
        exec(compile(EPISODE, "<episode>", "exec"), namespace)  # the same code, in-process
    finally:
        sys.stdout, sys.argv = stdout, argv
    assert buffer.getvalue().strip() == first
    assert _digest_in_subprocess(8, "offdiag") != first


def test_env_pickles_mid_episode_and_the_copy_continues_identically():
    env = gym.make(ENV_ID, **SHORT)
    env.reset(seed=3)
    for _ in range(8):  # on the plate by now
        env.step(np.full(15, 0.3, np.float32))
    copy = pickle.loads(pickle.dumps(env))
    for _ in range(5):
        action = np.full(15, -0.2, np.float32)
        a, b = env.step(action), copy.step(action)
        np.testing.assert_array_equal(a[0], b[0])
        assert a[1:4] == b[1:4]
    env.close()
    copy.close()


def _single_env_rollout(seed: int, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    env = gym.make(ENV_ID, **SHORT)
    obs = [env.reset(seed=seed)[0]]
    rewards = []
    for action in actions:
        o, r, *_ = env.step(action)
        obs.append(o)
        rewards.append(r)
    env.close()
    return np.array(obs), np.array(rewards)


@pytest.mark.slow  # spawned workers
def test_spawned_subproc_vec_env_matches_single_envs_bitwise():
    """SB3's SubprocVecEnv with the ``spawn`` start method (the env factory and the envs are
    pickled into fresh interpreters) gives the same observations and rewards as single envs."""
    from stable_baselines3.common.vec_env import SubprocVecEnv

    actions = np.random.default_rng(0).uniform(-1, 1, (6, 2, 15)).astype(np.float32)
    venv = SubprocVecEnv([lambda: gym.make(SPAWN_ID, **SHORT)] * 2, start_method="spawn")
    try:
        venv.seed(100)  # env i resets with seed 100 + i
        obs = [venv.reset()]
        rewards = []
        for step_actions in actions:
            o, r, done, _ = venv.step(step_actions)
            assert not done.any()
            obs.append(o)
            rewards.append(r)
    finally:
        venv.close()
    obs, rewards = np.array(obs), np.array(rewards)
    for i in range(2):
        single_obs, single_rewards = _single_env_rollout(100 + i, actions[:, i])
        np.testing.assert_array_equal(obs[:, i], single_obs)
        np.testing.assert_array_equal(rewards[:, i], single_rewards)


@pytest.mark.slow  # spawned workers
def test_async_vector_env_with_spawn_matches_single_envs_bitwise():
    actions = np.random.default_rng(1).uniform(-1, 1, (6, 2, 15)).astype(np.float32)
    venv = gym.vector.AsyncVectorEnv([lambda: gym.make(SPAWN_ID, **SHORT)] * 2, context="spawn")
    try:
        obs = [venv.reset(seed=[5, 6])[0]]
        rewards = []
        for step_actions in actions:
            o, r, *_ = venv.step(step_actions)
            obs.append(o)
            rewards.append(r)
    finally:
        venv.close()
    obs, rewards = np.array(obs), np.array(rewards)
    for i, seed in enumerate((5, 6)):
        single_obs, single_rewards = _single_env_rollout(seed, actions[:, i])
        np.testing.assert_array_equal(obs[:, i], single_obs)
        np.testing.assert_array_equal(rewards[:, i], single_rewards)


# ----------------------------------------------------------------------------- soak
@pytest.mark.slow  # 200 episodes
def test_short_soak_crashes_nothing_and_leaks_nothing():
    """The soak script's short form: 200 episodes over both pegs of the default (v1) env and
    all four action modes (half random, a quarter at the designed K, a quarter at corners of
    the action box). Long form: README."""
    report = soak(200, seed=1, env_ids=("pih_gym/PegInHole-v1", "pih_gym/PegInHole30-v1"))
    assert report.episodes == 200 and report.agent_steps >= 200
    assert report.crashes == 0, report.crash_tracebacks
    assert report.nan_observations == 0
    assert report.unflagged_blowups == 0 and 0 < report.peak_force_n < BLOWUP_FORCE_N
    # 25 rounds over the 8 cases: rounds 0, 1, 4, 5, … random (13), 2, 6, … designed (6),
    # 3, 7, … corner (6)
    assert report.episodes_per_kind == {"random": 104, "designed": 48, "corner": 48}
    assert len(report.episodes_per_case) == 8 and min(report.episodes_per_case.values()) == 25
    assert report.rss_growth_mb < 50.0
    assert report.successes + report.failures + report.truncations >= report.episodes - \
        report.divergences


def test_every_case_of_the_soak_sees_every_kind_of_episode():
    cases = 8
    seen = {c: {episode_kind(i, cases) for i in range(c, 32, cases)} for c in range(cases)}
    assert all(kinds == set(EPISODE_KINDS) for kinds in seen.values()), seen


def test_soak_counts_a_blow_up_the_plant_did_not_flag():
    info = {"max_force_n": 12.0, "lateral_error_m": 1e-3, "insertion_depth_m": 0.0,
            "sim_time_s": 1.0, "stiffness": np.eye(6), "stiffness_eigenvalues": np.ones(6),
            "hunting_width_m": float("inf")}  # not a state number: an inf width is allowed
    assert not blew_up(info)
    assert blew_up({**info, "max_force_n": 2 * BLOWUP_FORCE_N})
    assert blew_up({**info, "lateral_error_m": float("nan")})
    assert blew_up({**info, "stiffness": np.full((6, 6), np.inf)})


def test_soak_names_each_blow_up_episode_so_it_can_be_replayed(monkeypatch):
    """With the threshold lowered below every episode's peak each one is a "blow-up": the
    report keeps the first ``MAX_BLOWUP_RECORDS``, each with its index, case, kind, reset seed
    and the first step over the threshold, and the counts are unchanged by the recording."""
    import pih_gym.soak as soak_module

    plain = soak(8, seed=2, env_ids=("pih_gym/PegInHole-v2",), modes=("offdiag", "paper"))
    monkeypatch.setattr(soak_module, "BLOWUP_FORCE_N", -1.0)
    monkeypatch.setattr(soak_module, "MAX_BLOWUP_RECORDS", 5)
    report = soak(8, seed=2, env_ids=("pih_gym/PegInHole-v2",), modes=("offdiag", "paper"))
    assert report.unflagged_blowups == 8 and len(report.blowups) == 5
    assert report.agent_steps == plain.agent_steps and plain.blowups == []
    assert [b["index"] for b in report.blowups] == [0, 1, 2, 3, 4]
    assert [b["kind"] for b in report.blowups] == [episode_kind(i, 2) for i in range(5)]
    assert report.blowups[1]["case"] == ["pih_gym/PegInHole-v2", "paper"]
    assert all(b["first_step_over"] == 1 and b["steps"] >= 1 for b in report.blowups)
    assert len({b["reset_seed"] for b in report.blowups}) == 5


def test_soak_refuses_bad_arguments():
    with pytest.raises(ValueError, match="episodes"):
        soak(0)
    with pytest.raises(ValueError, match="'stiff'"):
        soak(1, modes=("stiff",))
