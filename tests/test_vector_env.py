"""The batched vector env equals N separate envs, bit for bit; its SB3 adapter trains.

Bitwise (``assert_array_equal``, ``==``), not within a tolerance: env ``i`` of the batch runs
the single env's own observation/reward code, and the batched controller's per-env arithmetic
is the same compiled code whatever the batch size (a row is computed exactly as a batch of
one), so nothing may differ — a tolerance would hide a shared-state bug.
"""

from __future__ import annotations

import numpy as np
import pytest

from pih_gym.envs.peg_in_hole import PegInHoleEnv
from pih_gym.envs.vector import BatchedPegInHole
from pih_gym.training.vec_env import BatchedPegInHoleVecEnv

#: Short episodes so that a few steps include terminations, truncations and autoresets.
SHORT = {"max_episode_s": 0.3}


def _assert_info_equal(vector_info: dict, i: int, info: dict, where: str) -> None:
    for key, value in info.items():
        assert vector_info[f"_{key}"][i], (where, key)
        if isinstance(value, dict):  # e.g. mujoco_warnings: a nested vector dict
            for name, count in value.items():
                assert vector_info[key][name][i] == count, (where, key, name)
            continue
        got = vector_info[key][i]
        if value is None:
            assert got is None, (where, key)
        else:
            np.testing.assert_array_equal(np.asarray(got), np.asarray(value), err_msg=where + key)


@pytest.mark.parametrize("kwargs", [
    SHORT,
    {**SHORT, "observe_velocity": True, "observe_stiffness": True, "friction": 0.3},
    # a new plant at every reset: the batch's PlantBatch must rebind to it
    {**SHORT, "clearance_range_m": (2e-5, 8e-5), "friction_range": (0.2, 0.5)},
    # the slide term reads each row's tip (every step counts as in contact, no allowance)
    {**SHORT, "reward_slide": 1000.0, "reward_slide_speed_m_s": 0.0,
     "reward_slide_contact_force_n": 0.0},
])
def test_batch_equals_separate_envs_bitwise_over_episodes_with_autoreset(kwargs):
    n, seed = 3, 11
    batch = BatchedPegInHole(n, **kwargs)
    singles = [PegInHoleEnv(**kwargs) for _ in range(n)]
    obs, info = batch.reset(seed=seed)
    for i, env in enumerate(singles):
        o, inf = env.reset(seed=seed + i)
        np.testing.assert_array_equal(obs[i], o)
        _assert_info_equal(info, i, inf, f"reset env {i}: ")
    rng = np.random.default_rng(0)
    needs_reset = [False] * n
    resets = 0
    for t in range(14):
        actions = rng.uniform(-1, 1, (n, batch.single_action_space.shape[0])).astype(np.float32)
        obs, rewards, terminated, truncated, info = batch.step(actions)
        for i, env in enumerate(singles):
            if needs_reset[i]:  # next-step autoreset: the action is ignored
                o, inf = env.reset()
                r, term, trunc = 0.0, False, False
                resets += 1
            else:
                o, r, term, trunc, inf = env.step(actions[i])
            where = f"step {t} env {i}: "
            np.testing.assert_array_equal(obs[i], o, err_msg=where)
            assert rewards[i] == r, where
            assert terminated[i] == term and truncated[i] == trunc, where
            _assert_info_equal(info, i, inf, where)
            needs_reset[i] = term or trunc
            for e in (batch.envs[i], env):  # the env's own plant is the one stepped
                assert abs(e.loop.plant.time_s - e.loop.time_s) < 1e-9, where
    assert resets >= n  # every env went through at least one autoreset
    batch.close()


def test_reset_mask_and_seed_list():
    batch = BatchedPegInHole(2, **SHORT)
    obs, _ = batch.reset(seed=[4, 9])
    single = PegInHoleEnv(**SHORT)
    np.testing.assert_array_equal(obs[1], single.reset(seed=9)[0])
    batch.step(np.zeros((2, 15), np.float32))
    obs2, info = batch.reset(seed=[None, 4], options={"reset_mask": np.array([False, True])})
    np.testing.assert_array_equal(obs2[1], single.reset(seed=4)[0])
    assert list(info["_is_success"]) == [False, True]


@pytest.mark.parametrize("bad", [0, -2, 1.5, "4", True])
def test_bad_num_envs_raises_naming_the_value(bad):
    with pytest.raises(ValueError, match=f"num_envs.*{bad!r}"):
        BatchedPegInHole(bad)


def test_unknown_env_kwarg_raises_naming_it():
    with pytest.raises(ValueError, match="peg_diamter_m"):
        BatchedPegInHole(2, peg_diamter_m=0.03)


def test_step_before_reset_and_bad_action_shape_raise():
    batch = BatchedPegInHole(2, **SHORT)
    with pytest.raises(RuntimeError, match="reset"):
        batch.step(np.zeros((2, 15), np.float32))
    batch.reset(seed=0)
    with pytest.raises(ValueError, match=r"\(2, 15\)"):
        batch.step(np.zeros((3, 15), np.float32))


@pytest.mark.slow  # trains
def test_sb3_adapter_same_step_autoreset_and_a_short_ppo_learn():
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_checker import check_env  # noqa: F401
    from stable_baselines3.common.vec_env import VecEnv

    venv = BatchedPegInHoleVecEnv(2, **SHORT)
    assert isinstance(venv, VecEnv)
    venv.seed(3)
    obs = venv.reset()
    single = PegInHoleEnv(**SHORT)
    np.testing.assert_array_equal(obs[1], single.reset(seed=4)[0])
    done_seen = False
    for _ in range(8):
        venv.step_async(np.zeros((2, 15), np.float32))
        obs, rewards, dones, infos = venv.step_wait()
        assert obs.shape == (2, 12) and rewards.dtype == np.float32 and len(infos) == 2
        for i in np.flatnonzero(dones):
            done_seen = True
            assert infos[i]["terminal_observation"].shape == (12,)
            assert "TimeLimit.truncated" in infos[i]
    assert done_seen
    assert venv.get_attr("dt") == [single.dt, single.dt]
    model = PPO("MlpPolicy", venv, n_steps=64, batch_size=32, n_epochs=1, seed=0, device="cpu")
    model.learn(total_timesteps=256)
    assert model.num_timesteps >= 256
    venv.close()


def test_exported_from_the_envs_package():
    import pih_gym.envs as envs

    assert envs.BatchedPegInHole is BatchedPegInHole
    assert envs.PegInHoleEnv is PegInHoleEnv
    with pytest.raises(AttributeError, match="nope"):
        envs.nope  # noqa: B018
