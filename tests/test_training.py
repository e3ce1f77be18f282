"""Training infrastructure: YAML hyperparameters, PPO/SAC runs on the real env with short
episodes, saving and loading, VecNormalize, --resume, atomic checkpoints under SIGKILL. The tests
that train (tiny runs, seconds each) are marked ``slow``."""

from __future__ import annotations

import json
import os
import pickle
import random
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch
import yaml

import pih_gym
from pih_gym.artifacts import model_file, pretrained_models, read_model_meta
from pih_gym.cli import build_parser, main
from pih_gym.evaluation import GRIDS
from pih_gym.policies import SB3Policy, load_policy, policy_env_kwargs
from pih_gym.training import checkpoints as ckpt
from pih_gym.training.config import (
    EVAL_OFFSETS_M,
    LinearSchedule,
    TrainConfig,
    algo_class,
    algo_kwargs,
    default_hyperparams_path,
    load_hyperparams,
    normalize_kwargs,
    parse_overrides,
    resolve_config,
    validate_hyperparams,
)
from pih_gym.training.envs import EnvFactory, HeldOutOffsets, evaluation_factories
from pih_gym.training.run import (
    load_trained,
    package_versions,
    resume,
    resume_config,
    train,
)

SHORT = {"max_episode_s": 0.5}  # 10 agent steps per episode
V0, V30 = "pih_gym/PegInHole-v0", "pih_gym/PegInHole30-v0"
TINY = {
    "ppo": {"policy": "MlpPolicy", "n_timesteps": 128, "n_envs": 1, "normalize": True,
            "n_steps": 64, "batch_size": 32, "n_epochs": 2,
            "policy_kwargs": {"net_arch": [32, 32]}},
    "sac": {"policy": "MlpPolicy", "n_timesteps": 128, "n_envs": 1, "normalize": True,
            "buffer_size": 1000, "learning_starts": 32, "batch_size": 32,
            "train_freq": 1, "gradient_steps": 1, "policy_kwargs": {"net_arch": [32, 32]}},
}
FAST_EVAL = {"eval_freq": 64, "eval_offsets_m": ((0.003, 0.002), (-0.003, -0.002)),
             "eval_n_envs": 1, "checkpoint_freq": 64}


@pytest.fixture(scope="module")
def tiny_yaml(tmp_path_factory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("hyperparams")
    files = {}
    for algo, section in TINY.items():
        files[algo] = root / f"{algo}.yml"
        files[algo].write_text(yaml.safe_dump({V0: section, V30: section}))
    return files


def tiny_config(algo: str, tiny_yaml, **options) -> TrainConfig:
    """A tiny run in the ``subproc`` layout (single envs with a Monitor file each; the batched
    layouts have their own tests in ``test_train_layouts.py``)."""
    run = {"layout": "subproc", **FAST_EVAL, **options}
    env_kwargs = run.pop("env_kwargs", SHORT)
    total = run.pop("total_timesteps", None)
    n_envs = run.pop("n_envs", None)
    env_id = run.pop("env_id", V0)
    return resolve_config(algo, env_id, hyperparams_file=tiny_yaml[algo], env_kwargs=env_kwargs,
                          total_timesteps=total, n_envs=n_envs, **run)


@pytest.fixture(scope="module")
def ppo_run(tmp_path_factory, tiny_yaml):
    run_dir = tmp_path_factory.mktemp("runs") / "ppo"
    config = tiny_config("ppo", tiny_yaml)
    return config, train(config, run_dir, argv=["test"], progress_bar=False, verbose=0)


@pytest.fixture(scope="module")
def sac_run(tmp_path_factory, tiny_yaml):
    run_dir = tmp_path_factory.mktemp("runs") / "sac"
    config = tiny_config("sac", tiny_yaml)
    return config, train(config, run_dir, argv=["test"], progress_bar=False, verbose=0)


def short_env(**kwargs):
    config = {**SHORT, **kwargs}
    return gym.make(V0, max_episode_steps=10, **config)


# ----------------------------------------------------------------------------- hyperparameters
@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_shipped_hyperparams_cover_both_env_ids_and_build_the_model(algo):
    path = default_hyperparams_path(algo)
    assert path == Path(pih_gym.__file__).parents[1] / "training" / "hyperparams" / f"{algo}.yml"
    data = yaml.safe_load(path.read_text())
    assert set(pih_gym.ENV_IDS) <= set(data)
    for env_id in pih_gym.ENV_IDS:
        config = resolve_config(algo, env_id)
        assert config.n_envs == 16 and config.total_timesteps >= 100_000
        assert config.hyperparams["normalize"] is True
        assert isinstance(config.hyperparams["policy_kwargs"], dict)
    from stable_baselines3.common.vec_env import DummyVecEnv

    venv = DummyVecEnv([lambda: short_env()])
    model = algo_class(algo)(env=venv, device="cpu", **algo_kwargs(algo, config.hyperparams))
    assert model.action_space.shape == (15,)
    venv.close()


def test_hyperparams_yaml_is_validated_without_eval(tmp_path):
    def check(section, match):
        path = tmp_path / "hp.yml"
        path.write_text(yaml.safe_dump({V0: section}))
        with pytest.raises(ValueError, match=match):
            load_hyperparams(path, "ppo", V0)

    base = dict(TINY["ppo"])
    check({**base, "policy_kwargs": "dict(net_arch=[64, 64])"}, "not evaluated")
    check({**base, "normalize": "dict(norm_obs=True)"}, "not evaluated")
    check({**base, "learnin_rate": 1e-3}, "learnin_rate")
    check({**base, "policy_kwargs": {"net_arch": [64, 64], "netarch": 1}}, "netarch")
    check({**base, "policy_kwargs": {"net_arch": "64x64"}}, "net_arch")
    check({**base, "policy_kwargs": {"activation_fn": "nn.Sigmoidal"}}, "activation_fn")
    check({**base, "env_wrapper": "gymnasium.wrappers.RescaleAction"}, "not supported")
    check({**base, "learning_rate": "cosine_1e-3"}, "learning_rate")
    check({**base, "policy": "CnnPolicy"}, "MlpPolicy")
    with pytest.raises(ValueError, match="PegInHole30-v0"):
        path = tmp_path / "hp.yml"
        path.write_text(yaml.safe_dump({V0: base}))
        load_hyperparams(path, "ppo", V30)


def test_hyperparams_become_sb3_objects_and_cli_overrides_win(tiny_yaml):
    import torch.nn as nn

    hp = {**TINY["ppo"], "learning_rate": "lin_1e-3", "clip_range": 0.1,
          "policy_kwargs": {"net_arch": {"pi": [16], "vf": [16]}, "activation_fn": "relu"}}
    validate_hyperparams("ppo", hp)
    kwargs = algo_kwargs("ppo", hp)
    assert isinstance(kwargs["learning_rate"], LinearSchedule)
    assert kwargs["learning_rate"](0.5) == pytest.approx(5e-4)
    assert kwargs["policy_kwargs"]["activation_fn"] is nn.ReLU
    assert "n_timesteps" not in kwargs and "normalize" not in kwargs
    assert normalize_kwargs("ppo", hp) == {"norm_obs": True, "norm_reward": True, "gamma": 0.99}
    assert normalize_kwargs("sac", {**TINY["sac"], "gamma": 0.95,
                                    "normalize": {"norm_reward": False}})["norm_reward"] is False
    assert algo_kwargs("sac", {**TINY["sac"], "train_freq": [1, "episode"]})["train_freq"] == \
        (1, "episode")
    overrides = parse_overrides(["learning_rate=0.001", 'policy_kwargs={"net_arch": [8]}'])
    config = resolve_config("ppo", V0, hyperparams_file=tiny_yaml["ppo"], overrides=overrides,
                            n_envs=3, total_timesteps=999, env_kwargs=SHORT)
    assert config.n_envs == 3 and config.total_timesteps == 999
    assert config.hyperparams["learning_rate"] == 0.001
    assert config.hyperparams["policy_kwargs"] == {"net_arch": [8]}
    with pytest.raises(ValueError, match="bogus"):
        resolve_config("ppo", V0, hyperparams_file=tiny_yaml["ppo"], env_kwargs={"bogus": 1})


@pytest.mark.slow  # trains
def test_config_yml_round_trips(ppo_run):
    config, result = ppo_run
    loaded = TrainConfig.load(result.run_dir)
    assert loaded == config
    data = yaml.safe_load((result.run_dir / "config.yml").read_text())
    assert data["env_seeds"] == "spawn" and data["seeds"] == config.seeds()
    assert data["seeds"]["model"] == 0 and len(data["seeds"]["train_envs"]) == 1
    assert data["env_config"]["max_episode_s"] == 0.5
    assert data["policy_interface"]["action_mode"] == "offdiag"


# ----------------------------------------------------------------------------- envs
def test_held_out_offsets_are_off_the_grids_and_split_among_eval_envs():
    grid = {p for name in GRIDS for p in GRIDS[name]}
    offsets_mm = {(round(dx * 1e3, 6), round(dy * 1e3, 6)) for dx, dy in EVAL_OFFSETS_M}
    assert len(offsets_mm) == 8 and not offsets_mm & grid
    factories = evaluation_factories(V0, SHORT, 2, 10, EVAL_OFFSETS_M)
    assert sorted(o for f in factories for o in f.offsets_m) == sorted(EVAL_OFFSETS_M)
    env = HeldOutOffsets(short_env(), EVAL_OFFSETS_M[:3])
    seen = [tuple(env.reset(seed=i)[1]["hole_offset_m"]) for i in range(4)]
    np.testing.assert_allclose(seen, [*EVAL_OFFSETS_M[:3], EVAL_OFFSETS_M[0]])
    env.close()


def test_env_factory_sets_one_torch_thread_and_monitors_success():
    before = torch.get_num_threads()
    try:
        torch.set_num_threads(2)
        env = EnvFactory(V0, SHORT, 10, torch_threads=1)()
        assert torch.get_num_threads() == 1
    finally:
        torch.set_num_threads(before)
    env.reset(seed=0)
    done, info = False, {}
    while not done:
        _, _, terminated, truncated, info = env.step(env.action_space.sample())
        done = terminated or truncated
    assert "is_success" in info["episode"] or "is_success" in info
    assert env.get_wrapper_attr("info_keywords") == ("is_success",)
    env.close()


# ----------------------------------------------------------------------------- env seeds
def test_every_training_seed_has_its_own_env_seed_streams():
    """New runs (``spawn``): seeds 0, 1, 2 with 16 training and 2 evaluation envs, and each
    one's resumed invocation, share no env seed; the old ``offset`` scheme shared 14-15 of 16
    between neighbouring seeds."""
    def seeds(seed, start=0, **options):
        found = resolve_config("ppo", V0, n_envs=16, seed=seed, eval_n_envs=2,
                               **options).seeds(start)
        return found["train_envs"] + found["eval_envs"]

    streams = [seeds(s, start) for s in (0, 1, 2) for start in (0, 50_000)]
    drawn = [v for stream in streams for v in stream]
    assert len(drawn) == 6 * 18 and len(set(drawn)) == len(drawn)
    assert all(isinstance(v, int) and 0 <= v < 2**32 for v in drawn)
    assert seeds(1) == seeds(1)  # a run's seeds are its config's, reproducibly
    old = [set(seeds(s, env_seeds="offset")[:16]) for s in (0, 1, 2)]
    assert (len(old[0] & old[1]), len(old[1] & old[2]), len(old[0] & old[2])) == (15, 15, 14)


def test_the_offset_scheme_is_named_recorded_and_reproduces_every_committed_run(tiny_yaml):
    """Every committed run directory predates the key: its config.yml loads as ``offset`` and
    gives the seeds each of its invocations recorded in command.json. A new run chooses the
    scheme by the hyperparameter ``env_seeds`` (a sweep file, ``--params``), recorded in its
    config.yml as the field."""
    root = Path(pih_gym.__file__).resolve().parents[1]
    files = [*root.glob("docs/**/command.json"), *root.glob("training/pretrained/*/command.json")]
    runs = sorted(p.parent for p in files if (p.parent / "config.yml").is_file())
    assert len(runs) >= 24  # docs/learned/v1/runs: 15, training/pretrained: 9
    for run in runs:
        config = TrainConfig.load(run)
        assert config.env_seeds == "offset", run
        for invocation in json.loads((run / "command.json").read_text())["invocations"]:
            assert config.seeds(invocation["start_timesteps"]) == invocation["seeds"], run
    chosen = resolve_config("ppo", V0, hyperparams_file=tiny_yaml["ppo"], seed=1,
                            overrides=parse_overrides(["env_seeds=offset"]))
    assert chosen.env_seeds == "offset" and "env_seeds" not in chosen.hyperparams
    assert chosen.seeds() == {"model": 1, "train_envs": [1], "eval_envs": [1001]}
    new = resolve_config("ppo", V0, hyperparams_file=tiny_yaml["ppo"])
    assert new.env_seeds == "spawn" and TrainConfig.from_dict(new.to_dict()) == new
    with pytest.raises(ValueError, match="env_seeds must be one of"):
        resolve_config("ppo", V0, hyperparams_file=tiny_yaml["ppo"],
                       overrides={"env_seeds": "random"})
    with pytest.raises(ValueError, match="env_seeds given twice"):
        resolve_config("ppo", V0, hyperparams_file=tiny_yaml["ppo"], env_seeds="spawn",
                       overrides={"env_seeds": "offset"})


class _Stop(Exception):
    pass


def test_a_run_resets_its_training_and_evaluation_envs_with_its_config_s_seeds(
        tiny_yaml, tmp_path, monkeypatch):
    """``train`` seeds each env by :meth:`TrainConfig.seeds` (SB3's ``venv.seed(s)`` alone
    would give ``s + i``); checked at the start of ``learn``, which is stopped there."""
    from stable_baselines3 import PPO

    seen = {}

    def learn(self, total_timesteps, callback=None, **kwargs):
        seen["train"] = list(self.get_env().unwrapped._seeds)
        evaluation = next(c for c in callback.callbacks if hasattr(c, "eval_env"))
        seen["eval"] = list(evaluation.eval_env.unwrapped._seeds)
        raise _Stop

    monkeypatch.setattr(PPO, "learn", learn)
    config = tiny_config("ppo", tiny_yaml, layout="batched", n_envs=2, seed=3)
    with pytest.raises(_Stop):
        train(config, tmp_path / "run", argv=["test"], progress_bar=False, verbose=0)
    expected = config.seeds()
    assert seen == {"train": expected["train_envs"], "eval": expected["eval_envs"]}
    assert seen["train"] != [3, 4]  # not SB3's seed + i


# ----------------------------------------------------------------------------- PPO and SAC
@pytest.mark.parametrize("run", ["ppo_run", "sac_run"])
@pytest.mark.slow  # trains
def test_learns_saves_and_the_final_model_loads_and_predicts(run, request):
    config, result = request.getfixturevalue(run)
    run_dir = result.run_dir
    assert result.num_timesteps == 128 and result.steps_per_s > 0
    for name in ("config.yml", "command.json", "versions.json", "throughput.json", "model.zip",
                 "vecnormalize.pkl", "env_kwargs.json", "model.json", "eval/evaluations.npz",
                 "best/model.zip", "best/vecnormalize.pkl", "best/env_kwargs.json",
                 "logs/run_1/progress.csv", "logs/run_1/train_0.monitor.csv"):
        assert (run_dir / name).is_file(), name
    versions = json.loads((run_dir / "versions.json").read_text())
    for key in ("python", "numpy", "torch", "stable_baselines3", "gymnasium", "mujoco", "pin",
                "pih_gym"):
        assert versions[key], key
    assert json.loads((run_dir / "command.json").read_text())["invocations"][0]["argv"] == \
        ["test"]
    throughput = json.loads((run_dir / "throughput.json").read_text())
    assert throughput["total"]["agent_steps"] == 128 and throughput["total"]["steps_per_s"] > 0
    with np.load(run_dir / "eval" / "evaluations.npz") as evaluations:
        assert list(evaluations["timesteps"]) == [64, 128]
        assert evaluations["successes"].shape == (2, 2)
    assert "is_success" in (run_dir / "logs/run_1/train_0.monitor.csv").read_text().split("\n")[1]
    steps = sorted(c.step for c in ckpt.CheckpointManager(run_dir).complete())
    assert steps == [64, 128]  # keep_checkpoints=2 pruned step 0
    sidecar = policy_env_kwargs(run_dir / "model.zip")
    assert sidecar["action_mode"] == "offdiag" and "max_episode_s" not in sidecar

    env = short_env()
    policy = load_policy(run_dir / "model.zip", env)
    assert isinstance(policy, SB3Policy) and policy.vecnormalize is not None
    assert type(policy.model).__name__ == config.algo.upper()
    obs, _ = env.reset(seed=3)
    action, _ = policy.predict(obs)
    assert action.shape == (15,) and np.all(np.abs(action) <= 1)
    batch, _ = policy.predict(np.stack([obs, obs]))
    assert batch.shape == (2, 15)
    model, vecnormalize = load_trained(run_dir, V0, SHORT, algo=config.algo)
    assert model.num_timesteps == 128 and vecnormalize.training is False
    env.close()


@pytest.mark.slow  # trains
def test_sac_checkpoints_carry_the_replay_buffer(sac_run):
    from stable_baselines3.common.save_util import load_from_pkl

    _, result = sac_run
    newest = ckpt.CheckpointManager(result.run_dir).newest()
    assert newest.step == 128 and newest.replay_buffer_path is not None
    buffer = load_from_pkl(newest.replay_buffer_path)
    assert buffer.size() == 128


def test_vecnormalize_statistics_round_trip(tmp_path):
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    venv = VecNormalize(DummyVecEnv([lambda: short_env()]), gamma=0.97, clip_obs=5.0)
    venv.reset()
    for _ in range(15):
        venv.step(np.random.default_rng(0).uniform(-1, 1, (1, 15)).astype(np.float32))
    model = algo_class("ppo")(env=venv, device="cpu", **algo_kwargs("ppo", TINY["ppo"]))
    checkpoint = ckpt.CheckpointManager(tmp_path).save(model, venv, meta={}, env_kwargs={})
    ckpt.publish_model(model, venv, tmp_path / "final", meta={}, env_kwargs={})
    for path in (checkpoint.vecnormalize_path, tmp_path / "final" / "vecnormalize.pkl"):
        loaded = VecNormalize.load(str(path), DummyVecEnv([lambda: short_env()]))
        for ours, theirs in ((venv.obs_rms, loaded.obs_rms), (venv.ret_rms, loaded.ret_rms)):
            np.testing.assert_array_equal(ours.mean, theirs.mean)
            np.testing.assert_array_equal(ours.var, theirs.var)
            assert ours.count == theirs.count
        assert (loaded.gamma, loaded.clip_obs, loaded.norm_obs, loaded.norm_reward) == \
            (0.97, 5.0, True, True)
        obs = np.random.default_rng(1).normal(size=(4, 12)).astype(np.float32)
        np.testing.assert_array_equal(venv.normalize_obs(obs), loaded.normalize_obs(obs))
        loaded.close()
    venv.close()


# ----------------------------------------------------------------------------- resume
@pytest.mark.slow  # trains
def test_resume_continues_the_step_counter_and_the_replay_buffer(tmp_path, tiny_yaml):
    from stable_baselines3.common.save_util import load_from_pkl

    run_dir = tmp_path / "sac"
    config = tiny_config("sac", tiny_yaml, eval_freq=0)
    first = train(config, run_dir, progress_bar=False, verbose=0)
    assert first.num_timesteps == 128
    buffer_before = load_from_pkl(first.checkpoint.replay_buffer_path)
    second = resume(run_dir, total_timesteps=224, progress_bar=False, verbose=0)
    assert (second.start_timesteps, second.num_timesteps) == (128, 224)  # 128 before + 96 new
    buffer_after = load_from_pkl(second.checkpoint.replay_buffer_path)
    assert buffer_after.size() == 224
    np.testing.assert_array_equal(buffer_after.observations[:128],
                                  buffer_before.observations[:128])
    model, _ = load_trained(run_dir / "model.zip")
    assert model.num_timesteps == 224
    invocations = json.loads((run_dir / "command.json").read_text())["invocations"]
    assert [i["start_timesteps"] for i in invocations] == [0, 128]
    assert invocations[1]["seeds"]["model"] == 128
    assert TrainConfig.load(run_dir).total_timesteps == 224
    throughput = json.loads((run_dir / "throughput.json").read_text())
    assert [r["agent_steps"] for r in throughput["invocations"]] == [128, 96]
    assert (run_dir / "logs" / "run_2" / "progress.csv").is_file()
    with pytest.raises(ValueError, match=r"has finished: its newest checkpoint is at 224 agent "
                                         r"steps.*--total-timesteps 448"):
        resume(run_dir, progress_bar=False, verbose=0)  # budget reached: refused, says the fix
    assert not (run_dir / "logs" / "run_3").exists()  # and nothing written
    assert len(json.loads((run_dir / "command.json").read_text())["invocations"]) == 2
    (run_dir / "model.zip").unlink()  # killed after its last checkpoint, before publishing
    published = resume(run_dir, progress_bar=False, verbose=0)  # publishes, trains nothing
    assert (published.start_timesteps, published.num_timesteps) == (224, 224)
    assert load_trained(run_dir / "model.zip")[0].num_timesteps == 224
    with pytest.raises(ValueError, match="has finished"):
        resume(run_dir, progress_bar=False, verbose=0)


@pytest.mark.slow  # trains
def test_cli_torch_threads_is_checked_and_fixed_for_a_run(tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["train", "--algo", "sac", "--env", V0, "--torch-threads", "0", "--quiet",
              "--out", str(tmp_path / "sac")])
    assert exit_info.value.code == 2
    assert "torch_threads must be an integer >= 1, got 0" in capsys.readouterr().err


def test_cli_trains_with_subprocess_envs_and_resumes(tmp_path, tiny_yaml, capsys):
    run_dir = tmp_path / "ppo2"
    common = ["--algo", "ppo", "--env", V0, "--env-kwargs", "max_episode_s=0.5",
              "--hyperparams", str(tiny_yaml["ppo"])]
    assert main(["train", *common, "--n-envs", "2", "--params", "n_steps=32",
                 "--total-timesteps", "64", "--eval-freq", "0", "--quiet", "--layout", "subproc",
                 "--out", str(run_dir)]) == 0
    config = TrainConfig.load(run_dir)
    assert (config.n_envs, config.hyperparams["n_steps"], config.eval_freq) == (2, 32, 0)
    assert (run_dir / "logs/run_1/train_1.monitor.csv").is_file()
    assert load_trained(run_dir)[0].num_timesteps == 64
    assert main(["train", "--resume", str(run_dir), "--total-timesteps", "128", "--quiet"]) == 0
    assert load_trained(run_dir)[0].num_timesteps == 128  # 64 before + 64 new
    capsys.readouterr()
    with pytest.raises(SystemExit) as exit_info:  # the learner's threads are the run's own
        main(["train", "--resume", str(run_dir), "--torch-threads", "2", "--quiet"])
    assert exit_info.value.code == 2
    assert "--resume cannot change torch_threads" in capsys.readouterr().err
    for budget in ([], ["--total-timesteps", "128"]):  # a finished run: exit 2, the fix, no logs
        with pytest.raises(SystemExit) as exit_info:
            main(["train", "--resume", str(run_dir), *budget, "--quiet"])
        assert exit_info.value.code == 2
        assert "has finished" in (err := capsys.readouterr().err), err
        assert "--total-timesteps 256" in err, err
        assert sorted(p.name for p in (run_dir / "logs").iterdir()) == ["run_1", "run_2"]
    with pytest.raises(SystemExit) as exit_info:  # a new run refuses a non-empty directory
        main(["train", *common, "--quiet", "--out", str(run_dir)])
    assert exit_info.value.code == 2


@pytest.mark.slow  # trains
def test_resume_refuses_a_changed_config(ppo_run):
    _, result = ppo_run
    run_dir = result.run_dir
    with pytest.raises(ValueError, match=r"offdiag.*paper"):
        resume_config(run_dir, env_kwargs={**SHORT, "action_mode": "paper"})
    with pytest.raises(ValueError, match=r"PegInHole-v0.*PegInHole30-v0"):
        resume_config(run_dir, env_id=V30)
    with pytest.raises(ValueError, match=r"algo: run 'ppo', requested 'sac'"):
        resume_config(run_dir, algo="sac")
    with pytest.raises(ValueError, match="n_envs"):
        resume_config(run_dir, n_envs=4)
    with pytest.raises(ValueError, match="seed: run 0, requested 5"):
        resume_config(run_dir, seed=5)
    with pytest.raises(ValueError, match="cannot change eval_offsets_m"):
        resume_config(run_dir, eval_offsets_m=((0.0, 0.0),))
    same = resume_config(run_dir, env_kwargs=dict(SHORT), algo="ppo", env_id=V0)
    assert same == TrainConfig.load(run_dir)
    changed = resume_config(run_dir, total_timesteps=512, eval_freq=0, checkpoint_freq=32)
    assert (changed.total_timesteps, changed.hyperparams["n_timesteps"], changed.eval_freq,
            changed.checkpoint_freq) == (512, 512, 0, 32)


@pytest.mark.slow  # trains
def test_loading_for_another_action_mode_or_env_id_names_both(ppo_run):
    _, result = ppo_run
    with pytest.raises(ValueError, match=r"action_mode='offdiag'.*action_mode='paper'"):
        load_trained(result.model_path, V0, {**SHORT, "action_mode": "paper"})
    with pytest.raises(ValueError, match=r"env_id='pih_gym/PegInHole-v0'.*"
                                         r"env_id='pih_gym/PegInHole30-v0'"):
        load_trained(result.model_path, V30, SHORT)
    with pytest.raises(ValueError, match="PPO model, requested SAC"):
        load_trained(result.model_path, algo="sac")
    newest = ckpt.CheckpointManager(result.run_dir).newest()
    with pytest.raises(ValueError, match="paper"):
        load_trained(newest.model_path, V0, {"action_mode": "paper"})


@pytest.mark.slow  # trains
def test_trained_model_runs_in_the_evaluation(ppo_run):
    from pih_gym.evaluation import evaluate

    _, result = ppo_run
    results = evaluate([result.model_path, "analytic"], pegs=[20], trials=1, env_kwargs=SHORT,
                       locations=[(0.0, 0.0), (3.0, 2.0)], progress=False, record_location=None)
    run_name = result.model_path.parent.name  # a run's model.zip is labelled by its directory
    assert [r.policy for r in results] == [run_name, run_name, "analytic", "analytic"]
    by_directory = evaluate([result.run_dir], pegs=[20], trials=1, env_kwargs=SHORT,
                            locations=[(3.0, 2.0)], progress=False, record_location=None)
    assert by_directory[0].policy == run_name  # a directory means its model.zip
    with pytest.raises(FileNotFoundError, match=r"holds no model\.zip"):
        evaluate([result.run_dir / "logs"], progress=False)


# ----------------------------------------------------------------------------- atomicity
def _small_model():
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    venv = VecNormalize(DummyVecEnv([lambda: short_env()]))
    model = algo_class("sac")(env=venv, device="cpu", **algo_kwargs("sac", TINY["sac"]))
    return model, venv


def test_a_failure_at_any_rename_or_fsync_keeps_the_newest_checkpoint_loadable(tmp_path,
                                                                              monkeypatch):
    model, venv = _small_model()
    manager = ckpt.CheckpointManager(tmp_path, keep=1)
    model.num_timesteps = 1
    manager.save(model, venv, meta={}, env_kwargs={}, replay_buffer=True)
    calls = []
    real = {"_rename": ckpt._rename, "_fsync_path": ckpt._fsync_path}

    def counting(name):
        def wrapper(*args):
            calls.append(name)
            return real[name](*args)
        return wrapper

    for name in real:
        monkeypatch.setattr(ckpt, name, counting(name))
    model.num_timesteps = 2
    manager.save(model, venv, meta={}, env_kwargs={}, replay_buffer=True)
    n_calls = len(calls)
    assert n_calls >= 10
    for fail_at in range(n_calls):
        step = 3 + fail_at
        counter = iter(range(10**6))

        def failing(name, fail_at=fail_at, counter=counter):
            def wrapper(*args):
                if next(counter) == fail_at:
                    raise OSError(f"injected failure in {name}")
                return real[name](*args)
            return wrapper

        for name in real:
            monkeypatch.setattr(ckpt, name, failing(name))
        model.num_timesteps = step
        with pytest.raises(OSError, match="injected"):
            manager.save(model, venv, meta={}, env_kwargs={}, replay_buffer=True)
        for name in real:
            monkeypatch.setattr(ckpt, name, real[name])
        fresh = ckpt.CheckpointManager(tmp_path, keep=1)  # cleans up leftovers
        newest = fresh.newest()
        assert newest is not None and newest.step in (step - 1, step)
        assert all(ckpt.read_checkpoint(p) for p in fresh.root.glob("step_*"))
        assert not [p for p in fresh.root.iterdir() if p.name.startswith(".")]
        algo_class("sac").load(str(newest.model_path), device="cpu")
        if newest.step != step:  # the failed step is redone without failures
            manager.save(model, venv, meta={}, env_kwargs={}, replay_buffer=True)
    venv.close()


WRITER = textwrap.dedent("""
    import sys
    import gymnasium as gym
    import pih_gym
    from stable_baselines3 import SAC
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize
    from pih_gym.training.checkpoints import CheckpointManager

    venv = VecNormalize(DummyVecEnv([lambda: gym.make("pih_gym/PegInHole-v0",
                                                      max_episode_s=0.5)]))
    model = SAC("MlpPolicy", venv, buffer_size=20000, device="cpu", seed=0,
                policy_kwargs={"net_arch": [64, 64]})
    manager = CheckpointManager(sys.argv[1], keep=2)
    newest = manager.newest()
    step = 1 if newest is None else newest.step + 1
    while True:
        model.num_timesteps = step
        manager.save(model, venv, meta={"step": step}, env_kwargs={}, replay_buffer=True)
        print(step, flush=True)
        step += 1
""")


@pytest.mark.slow  # trains
def test_sigkill_during_checkpoint_writes_never_breaks_the_newest_checkpoint(tmp_path):
    from stable_baselines3.common.save_util import load_from_pkl

    script = tmp_path / "writer.py"
    script.write_text(WRITER)
    run_dir = tmp_path / "run"
    rng = random.Random(4)
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    last_reported = 0
    for _ in range(4):
        proc = subprocess.Popen([sys.executable, str(script), str(run_dir)],
                                stdout=subprocess.PIPE, text=True, env=env)
        reported = [int(proc.stdout.readline()) for _ in range(2)]  # writing for a while now
        time.sleep(rng.uniform(0.0, 0.15))
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
        reported += [int(line) for line in proc.stdout.read().split()]
        proc.stdout.close()
        assert proc.returncode == -signal.SIGKILL
        assert reported[0] == last_reported + 1 or last_reported == 0
        last_reported = reported[-1]

        root = run_dir / ckpt.CHECKPOINTS_DIR
        assert all(ckpt.read_checkpoint(p) for p in root.glob("step_*")), "a partial step dir"
        newest = ckpt.CheckpointManager(run_dir, keep=2).newest()
        assert newest is not None and newest.step >= last_reported
        last_reported = newest.step
        model = algo_class("sac").load(str(newest.model_path), device="cpu")
        assert model.num_timesteps == newest.step
        with newest.vecnormalize_path.open("rb") as handle:
            assert pickle.load(handle).obs_rms.mean.shape == (12,)
        assert load_from_pkl(newest.replay_buffer_path).buffer_size == 20000
        assert (root / ckpt.LATEST_FILE).read_text().strip().startswith("step_")


@pytest.mark.slow  # trains
def test_a_training_run_killed_at_a_random_moment_resumes_losing_at_most_a_checkpoint(
        tmp_path, tiny_yaml):
    """SIGKILL a real ``pih-gym train`` (SAC, checkpoints every 40 steps) at a random moment
    after its checkpoint at step 80: every checkpoint left is complete and loads, the newest is at
    most two checkpoint periods behind the steps the run had logged (one if the kill missed a
    write), and --resume starts exactly there and finishes the budget."""
    from stable_baselines3.common.save_util import load_from_pkl

    run_dir = tmp_path / "killed"
    freq = 40
    command = [sys.executable, "-m", "pih_gym.cli", "train", "--algo", "sac", "--env", V0,
               "--env-kwargs", "max_episode_s=0.5", "--hyperparams", str(tiny_yaml["sac"]),
               "--total-timesteps", "100000", "--checkpoint-freq", str(freq),
               "--eval-freq", "0", "--quiet", "--out", str(run_dir)]
    proc = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    root = run_dir / ckpt.CHECKPOINTS_DIR
    deadline = time.monotonic() + 240
    def newest_step() -> int:
        return max((int(p.name.removeprefix("step_")) for p in root.glob("step_*")
                    if p.name.removeprefix("step_").isdigit()), default=-1)

    while newest_step() < 2 * freq and proc.poll() is None:
        assert time.monotonic() < deadline, "no second checkpoint within 240 s"
        time.sleep(0.05)
    assert proc.poll() is None, proc.stderr.read().decode()
    time.sleep(random.Random(11).uniform(0.0, 1.5))
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    proc.stderr.close()
    assert proc.returncode == -signal.SIGKILL

    complete = [ckpt.read_checkpoint(p) for p in root.glob("step_*")]
    assert complete and all(complete), "a partial checkpoint directory"
    newest = ckpt.CheckpointManager(run_dir, keep=2).newest()
    assert newest is not None and newest.step % freq == 0 and newest.step >= 2 * freq
    for checkpoint in complete:
        model = algo_class("sac").load(str(checkpoint.model_path), device="cpu")
        assert model.num_timesteps == checkpoint.step
        assert load_from_pkl(checkpoint.replay_buffer_path).size() == checkpoint.step
    logged = sum(int(line.split(",")[1]) for path in run_dir.glob("logs/run_1/*.monitor.csv")
                 for line in path.read_text().splitlines()[2:] if line)
    assert logged - newest.step <= 2 * freq, (logged, newest.step)

    budget = newest.step + 48
    assert main(["train", "--resume", str(run_dir), "--total-timesteps", str(budget),
                 "--quiet"]) == 0
    invocations = json.loads((run_dir / "command.json").read_text())["invocations"]
    assert invocations[-1]["start_timesteps"] == newest.step
    model, _ = load_trained(run_dir)
    assert model.num_timesteps == budget


# ----------------------------------------------------------------------------- curves
@pytest.mark.slow  # trains
def test_learning_curves_of_a_run(ppo_run, tmp_path):
    from pih_gym.training.curves import load_curves, parse_runs, plot_curves, rolling_mean

    config, result = ppo_run
    curves = load_curves(result.run_dir)
    assert curves.train_timesteps.size >= 128 // 10 - 1  # 10-step episodes, both rounds
    assert np.all(np.diff(curves.train_timesteps) > 0)
    assert curves.train_timesteps[-1] <= config.total_timesteps
    assert set(np.unique(curves.train_success)) <= {0.0, 1.0}
    np.testing.assert_array_equal(curves.eval_timesteps, [64, 128])
    assert np.all((curves.eval_success >= 0) & (curves.eval_success <= 1))
    assert (result.run_dir / "curves.png").is_file()  # written by the run itself
    png = plot_curves({"ppo": result.run_dir}, tmp_path / "curves.png",
                      baselines={"analytic": 0.5})
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    np.testing.assert_allclose(rolling_mean(np.array([1.0, 0.0, 1.0, 1.0]), 2),
                               [1.0, 0.5, 0.5, 1.0])
    with pytest.raises(FileNotFoundError, match="no monitor logs"):
        load_curves(tmp_path)
    sweep_run = tmp_path / "ppo_PegInHole-v0_action_mode=paper_seed0"  # a sweep trial's name
    sweep_run.mkdir()
    assert parse_runs([str(sweep_run), "ppo=runs/a", "runs/b"]) == {
        sweep_run.name: str(sweep_run), "ppo": "runs/a", "b": "runs/b"}


# ----------------------------------------------------------------------------- CLI
def test_cli_keeps_its_sub_commands_and_new_runs_need_algo_env_out(tmp_path, capsys):
    parser = build_parser()
    commands = parser._subparsers._group_actions[0].choices
    assert {"reproduce-induction", "evaluate", "train", "bench", "curves", "soak"} <= set(commands)
    with pytest.raises(SystemExit) as exit_info:
        main(["train", "--algo", "ppo", "--out", str(tmp_path / "x")])
    assert exit_info.value.code == 2
    assert "--env" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["train", "--resume", str(tmp_path / "missing")])
    assert "no run config" in capsys.readouterr().err
    assert package_versions()["pih_gym"] == pih_gym.__version__


# ----------------------------------------------------------------------------- shipped models
PRETRAINED = Path(__file__).resolve().parents[1] / "training" / "pretrained"


@pytest.mark.parametrize("name", list(pretrained_models()))
def test_shipped_pretrained_models_load_with_their_interface_and_act(name):
    """Every shipped model loads by name with its VecNormalize statistics and env_kwargs.json,
    acts deterministically within [-1, 1], and refuses an env of another action mode or peg by
    name."""
    directory = PRETRAINED / name
    assert pretrained_models()[name] == directory
    kwargs = policy_env_kwargs(name)
    meta = read_model_meta(model_file(name))
    env = gym.make(meta["env_id"], **SHORT, max_episode_steps=10, **kwargs)
    policy = load_policy(name, env)
    assert isinstance(policy, SB3Policy) and policy.vecnormalize is not None
    obs, _ = env.reset(seed=0, options={"hole_offset": (0.003, 0.0)})
    first, _ = policy.predict(obs, deterministic=True)
    again, _ = policy.predict(obs, deterministic=True)
    assert first.shape == env.action_space.shape and np.all(np.abs(first) <= 1.0)
    np.testing.assert_array_equal(first, again)
    env.step(first)
    env.close()
    other_peg = next(i for i in pih_gym.ENV_IDS if i != meta["env_id"])
    with pytest.raises(ValueError, match="differs in: env_id"):
        load_trained(name, other_peg, kwargs)
    other_mode = "offdiag" if kwargs["action_mode"] != "offdiag" else "paper"
    with pytest.raises(ValueError, match="differs in: action_mode"):
        load_trained(name, meta["env_id"], {**kwargs, "action_mode": other_mode})
    if kwargs["action_mode"] != "offdiag":
        with pytest.raises(ValueError, match="action_space"):
            load_policy(name, short_env())
