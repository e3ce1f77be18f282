"""The training env layouts step the same envs: bit for bit equal to lone envs on the same seeds.

``subproc`` (SB3's ``SubprocVecEnv`` of monitored single envs), ``batched``
(``BatchedPegInHoleVecEnv`` in this process) and ``subproc-batched`` (``SubprocBatchedVecEnv``:
a batched loop per worker process) must give env ``i`` of a run seeded ``s`` exactly the
trajectory of a lone ``PegInHoleEnv`` reset with ``s + i``, with SB3's same-step autoreset
(``terminal_observation``, ``TimeLimit.truncated``). Bitwise, as in ``tests/test_vector_env.py``.
"""

from __future__ import annotations

import os

import numpy as np
import pytest

from pih_gym.envs.peg_in_hole import PegInHoleEnv
from pih_gym.envs.registry import env_config
from pih_gym.training.envs import LAYOUTS, make_layout_vec_env
from pih_gym.training.vec_env import SubprocBatchedVecEnv

ENV_ID = "pih_gym/PegInHole-v0"
#: Short episodes (6 agent steps) so a few steps include truncations and autoresets.
SHORT = {"max_episode_s": 0.3}


def _lone_trajectories(n: int, seed: int, actions: list[np.ndarray]) -> list[tuple]:
    """Per vector step: (obs, rewards, dones, {i: terminal obs}, {i: TimeLimit.truncated}) of
    ``n`` lone envs seeded ``seed + i``, autoreset in the same step as SB3 does."""
    envs = [PegInHoleEnv(**SHORT) for _ in range(n)]
    first = np.stack([env.reset(seed=seed + i)[0] for i, env in enumerate(envs)])
    steps = [(first, None, None, {}, {})]
    for a in actions:
        obs, rewards, dones, terminal, truncated = [], [], [], {}, {}
        for i, env in enumerate(envs):
            o, r, term, trunc, _ = env.step(a[i])
            done = term or trunc
            if done:
                terminal[i] = o
                truncated[i] = bool(trunc and not term)
                o, _ = env.reset()
            obs.append(o)
            rewards.append(r)
            dones.append(done)
        steps.append((np.stack(obs), np.array(rewards), np.array(dones), terminal,
                      truncated))
    return steps


@pytest.mark.parametrize("layout", LAYOUTS)
def test_layout_equals_lone_envs_bitwise_across_autoresets(layout):
    n, seed, horizon = 3, 7, env_config(ENV_ID, SHORT).max_episode_steps
    rng = np.random.default_rng(1)
    actions = [rng.uniform(-1, 1, (n, 15)).astype(np.float32) for _ in range(2 * horizon + 1)]
    expected = _lone_trajectories(n, seed, actions)
    venv = make_layout_vec_env(layout, ENV_ID, SHORT, n, horizon, None, workers=2)
    try:
        venv.seed(seed)
        np.testing.assert_array_equal(venv.reset(), expected[0][0])
        ends = 0
        for t, (a, (obs, rewards, dones, terminal, truncated)) in enumerate(
                zip(actions, expected[1:], strict=True)):
            got_obs, got_rewards, got_dones, infos = venv.step(a)
            np.testing.assert_array_equal(got_obs, obs, err_msg=f"step {t}")
            # SubprocVecEnv keeps the env's float64 rewards, the batched adapters float32 (as
            # SB3's buffers do): equal after the same rounding
            np.testing.assert_array_equal(got_rewards, rewards.astype(got_rewards.dtype),
                                          err_msg=f"step {t}")
            np.testing.assert_array_equal(got_dones, dones, err_msg=f"step {t}")
            for i in range(n):
                assert ("terminal_observation" in infos[i]) == (i in terminal), (t, i)
                if i in terminal:
                    ends += 1
                    np.testing.assert_array_equal(infos[i]["terminal_observation"],
                                                  terminal[i])
                    assert infos[i]["TimeLimit.truncated"] == truncated[i]
                    assert "episode" in infos[i]  # Monitor / VecMonitor saw the episode end
        assert ends >= 2 * n  # every env ended two episodes and was autoreset
    finally:
        venv.close()


def _gone(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    return False


def test_close_leaves_no_worker_process():
    venv = SubprocBatchedVecEnv(3, workers=2, **SHORT)
    assert [s.stop - s.start for s in venv.slices] == [2, 1]
    pids = [p.pid for p in venv.processes]
    venv.seed(0)
    venv.reset()
    venv.step(np.zeros((3, 15), np.float32))
    venv.close()
    venv.close()  # idempotent
    assert all(p.exitcode == 0 for p in venv.processes)
    assert all(_gone(pid) for pid in pids)


def test_worker_exception_and_dead_worker_raise_clear_errors():
    venv = SubprocBatchedVecEnv(2, workers=2, **SHORT)
    try:
        # stepping before reset raises inside the workers' envs: the parent says which
        # worker and shows the worker's traceback
        with pytest.raises(RuntimeError, match=r"(?s)worker 0 \(envs 0\.\.0, pid \d+\) raised:.*"
                                               r"env 0 was not reset"):
            venv.step(np.zeros((2, 15), np.float32))
        venv.seed(0)  # the pipes stayed in step: the env still works
        assert venv.reset().shape == (2, 12)
        with pytest.raises(RuntimeError, match=r"(?s)raised:.*AttributeError"):
            venv.get_attr("no_such_attribute", indices=1)
        venv.processes[1].terminate()
        venv.processes[1].join()
        with pytest.raises(RuntimeError, match=r"worker 1 \(envs 1\.\.1, pid \d+\) "
                                               r"exited with code -15"):
            venv.step(np.zeros((2, 15), np.float32))
    finally:
        venv.close()
    assert not any(p.is_alive() for p in venv.processes)


def test_invalid_worker_counts_raise():
    for workers in (0, 3, 1.5):
        with pytest.raises(ValueError, match="workers"):
            SubprocBatchedVecEnv(2, workers=workers)
    with pytest.raises(ValueError, match="layout"):
        make_layout_vec_env("threads", ENV_ID, {}, 2, 300, None)
