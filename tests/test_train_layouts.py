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
    from pih_gym.training.config import resolve_config

    with pytest.raises(ValueError, match=r"layout must be one of .* got 'threads'"):
        resolve_config("ppo", ENV_ID, layout="threads")
    # the batched default, 16 envs, the rollout and update ratios of the 2-env runs before it
    ppo, sac = resolve_config("ppo", ENV_ID), resolve_config("sac", ENV_ID)
    assert ppo.layout == sac.layout == "subproc-batched" and ppo.n_envs == sac.n_envs == 16
    assert ppo.n_envs * ppo.hyperparams["n_steps"] == 2048
    assert sac.hyperparams["gradient_steps"] / (sac.hyperparams["train_freq"] * sac.n_envs) == 0.5


def test_a_run_config_written_before_layouts_existed_means_subproc(tmp_path):
    from pih_gym.training.config import TrainConfig, resolve_config

    data = resolve_config("ppo", ENV_ID, n_envs=2).to_dict()
    del data["layout"]
    assert TrainConfig.from_dict(data).layout == "subproc"


def _monitor_episodes(monitor_dir) -> list[tuple[int, bool, float]]:
    """(length, is_success, return) of every episode in the Monitor/VecMonitor CSVs."""
    import csv

    episodes = []
    for path in sorted(monitor_dir.glob("train_*.monitor.csv")):
        with path.open() as handle:
            assert handle.readline().startswith("#")  # SB3's JSON header line
            episodes += [(int(row["l"]), row["is_success"] == "True", float(row["r"]))
                         for row in csv.DictReader(handle)]
    return sorted(episodes)


def test_monitor_episode_counts_equal_those_of_single_envs_across_autoresets(tmp_path):
    n, seed, horizon = 3, 3, env_config(ENV_ID, SHORT).max_episode_steps
    rng = np.random.default_rng(2)
    actions = [rng.uniform(-1, 1, (n, 15)).astype(np.float32) for _ in range(3 * horizon - 2)]
    found = {}
    for layout in LAYOUTS:
        (tmp_path / layout).mkdir()
        venv = make_layout_vec_env(layout, ENV_ID, SHORT, n, horizon, tmp_path / layout,
                                   workers=2)
        try:
            venv.seed(seed)
            venv.reset()
            for a in actions:
                venv.step(a)
        finally:
            venv.close()
        found[layout] = _monitor_episodes(tmp_path / layout)
    single = found["subproc"]  # SB3's Monitor around each single env
    assert len(single) == 2 * n  # 3 horizons minus 2 steps: two whole episodes per env
    for layout in ("batched", "subproc-batched"):
        assert len(found[layout]) == len(single), layout
        assert [e[:2] for e in found[layout]] == [e[:2] for e in single], layout
        np.testing.assert_allclose([e[2] for e in found[layout]], [e[2] for e in single],
                                   rtol=1e-5, err_msg=layout)  # float32 vs float64 sums


TINY_PPO = {"policy": "MlpPolicy", "n_timesteps": 128, "n_envs": 2, "normalize": True,
            "n_steps": 32, "batch_size": 32, "n_epochs": 2, "policy_kwargs": {"net_arch": [32]}}


@pytest.mark.slow  # trains (three short PPO runs, with held-out evaluations)
@pytest.mark.parametrize("layout", ["batched", "subproc-batched"])
def test_training_on_a_batched_layout_is_reproducible_and_resumes(tmp_path, layout):
    import json

    import yaml

    from pih_gym.training.config import TrainConfig, resolve_config
    from pih_gym.training.run import load_trained, resume, train

    hyperparams = tmp_path / "ppo.yml"
    hyperparams.write_text(yaml.safe_dump({ENV_ID: TINY_PPO}))
    config = resolve_config("ppo", ENV_ID, hyperparams_file=hyperparams,
                            env_kwargs={"max_episode_s": 0.5}, seed=4, eval_freq=64,
                            eval_offsets_m=((0.003, 0.002), (-0.003, -0.002)),
                            checkpoint_freq=64, layout=layout)
    assert TrainConfig.load(_saved(config, tmp_path)).layout == layout
    runs = [train(config, tmp_path / f"run{k}", progress_bar=False, verbose=0)
            for k in range(2)]
    models = [load_trained(r.model_path)[0] for r in runs]
    for a, b in zip(models[0].policy.state_dict().values(), models[1].policy.state_dict().values(),
                    strict=True):
        assert np.array_equal(a.numpy(), b.numpy())  # same seed, same layout: same learning
    stats = [load_trained(r.model_path)[1] for r in runs]
    np.testing.assert_array_equal(stats[0].obs_rms.mean, stats[1].obs_rms.mean)
    episodes = [_monitor_episodes(r.run_dir / "logs" / "run_1") for r in runs]
    assert episodes[0] == episodes[1] and len(episodes[0]) >= 2 * 2  # 10-step episodes
    evaluations = [np.load(r.run_dir / "eval" / "evaluations.npz") for r in runs]
    assert list(evaluations[0]["timesteps"]) == [64, 128]  # VecNormalize synced to the eval env
    np.testing.assert_array_equal(evaluations[0]["results"], evaluations[1]["results"])
    throughput = json.loads((runs[0].run_dir / "throughput.json").read_text())
    assert throughput["invocations"][0]["layout"] == layout

    resumed = resume(runs[0].run_dir, total_timesteps=192, progress_bar=False, verbose=0)
    assert (resumed.start_timesteps, resumed.num_timesteps) == (128, 192)
    model, norm = load_trained(resumed.model_path)
    assert model.num_timesteps == 192
    assert norm.obs_rms.count > stats[0].obs_rms.count  # the statistics went on from the run's
    assert _monitor_episodes(runs[0].run_dir / "logs" / "run_2")


def _saved(config, tmp_path):
    path = tmp_path / "config.yml"
    path.write_text(config.to_yaml())
    return path
