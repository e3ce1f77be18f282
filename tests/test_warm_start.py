"""``initial_mean``: a new policy's mean action starts at a baseline design's."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.vec_env import DummyVecEnv

from pih_gym.designs import analytic_stiffness
from pih_gym.envs.registry import env_config
from pih_gym.policies import baseline_policy
from pih_gym.training.config import algo_kwargs, resolve_config
from pih_gym.training.run import _model

V0, V30 = "pih_gym/PegInHole-v0", "pih_gym/PegInHole30-v0"
SMALL = {"policy_kwargs": {"net_arch": [32, 32]}}


def new_model(algo: str, env_id: str, env_kwargs=None, **overrides):
    config = resolve_config(algo, env_id, overrides={**SMALL, **overrides}, n_envs=1,
                            env_kwargs=env_kwargs or {})
    venv = DummyVecEnv([lambda: gym.make(env_id, **config.env_kwargs)])
    return config, _model(config, venv, None, seed=0), venv


@pytest.mark.parametrize("algo", ["ppo", "sac"])
@pytest.mark.parametrize("env_id", [V0, V30])
def test_the_mean_action_is_the_design_for_any_observation(algo, env_id):
    config, model, venv = new_model(algo, env_id, initial_mean="analytic")
    design = baseline_policy("analytic", env_config(env_id, {})).action
    # the analytic design's two cross terms, ∓k in offdiag's 15 entries, nothing else
    k = analytic_stiffness(env_config(env_id, {}))
    assert np.count_nonzero(design) == 2 and abs(k[0, 4]) > 1000
    np.testing.assert_allclose(config.initial_action(), design)
    observations = np.random.default_rng(1).normal(
        scale=3.0, size=(20, *venv.observation_space.shape)).astype(np.float32)
    actions, _ = model.predict(observations, deterministic=True)
    np.testing.assert_allclose(actions, np.tile(design, (20, 1)), atol=1e-6)
    # without the key the mean is SB3's own: not the design
    _, plain, _ = new_model(algo, env_id)
    assert np.abs(plain.predict(observations, deterministic=True)[0] - design).max() > 1e-3


def test_a_warm_started_policy_moves_the_peg_as_the_design_does():
    env_kwargs = {"max_episode_s": 2.0}  # 40 steps
    _, model, _ = new_model("ppo", V0, env_kwargs=env_kwargs, initial_mean="analytic")
    design = gym.make(V0, **env_kwargs)
    design_policy = baseline_policy("analytic", design.unwrapped.config)
    learner = gym.make(V0, **env_kwargs)
    obs_d, _ = design.reset(seed=5, options={"hole_offset": (0.004, -0.003)})
    obs_l, _ = learner.reset(seed=5, options={"hole_offset": (0.004, -0.003)})
    start = obs_d.copy()
    for _ in range(40):
        obs_d, _, end_d, cut_d, _ = design.step(design_policy.predict(obs_d)[0])
        obs_l, _, end_l, cut_l, _ = learner.step(model.predict(obs_l, deterministic=True)[0])
        np.testing.assert_allclose(obs_l, obs_d, atol=1e-5)
        assert (end_l, cut_l) == (end_d, cut_d)
        if end_d or cut_d:
            break
    assert np.abs(obs_d - start).max() > 0.01  # the episode did move the peg


def test_paper_mode_starts_at_its_two_cross_terms():
    config, model, venv = new_model("ppo", V0, env_kwargs={"action_mode": "paper"},
                                    initial_mean="analytic")
    assert config.initial_action().shape == (2,)
    actions, _ = model.predict(np.zeros((1, *venv.observation_space.shape), np.float32),
                               deterministic=True)
    np.testing.assert_allclose(actions[0], config.initial_action(), atol=1e-6)


def test_a_design_for_another_delta_set_is_a_warm_start_too():
    config, model, venv = new_model("ppo", V0, initial_mean="analytic:delta_set_mm=6")
    six = baseline_policy("analytic", env_config(V0, {}), delta_set_m=0.006).action
    five = baseline_policy("analytic", env_config(V0, {})).action
    np.testing.assert_allclose(config.initial_action(), six)
    assert np.abs(six).max() > np.abs(five).max()  # a stronger design than the paper's
    actions, _ = model.predict(np.zeros((1, *venv.observation_space.shape), np.float32),
                               deterministic=True)
    np.testing.assert_allclose(actions[0], six, atol=1e-6)
    with pytest.raises(ValueError, match=r"delta_set_mm must be a finite number > 0"):
        resolve_config("ppo", V0, overrides={"initial_mean": "analytic:delta_set_mm=0"})


def test_bad_initial_means_are_refused_by_name():
    with pytest.raises(ValueError, match=r"initial_mean='symmetric'.*cannot be expressed"):
        resolve_config("ppo", V0, overrides={"initial_mean": "symmetric"})
    with pytest.raises(ValueError, match=r"initial_mean='nope'.*unknown baseline"):
        resolve_config("ppo", V0, overrides={"initial_mean": "nope"})
    with pytest.raises(ValueError, match=r"initial_mean must be a baseline name.*3"):
        resolve_config("sac", V0, overrides={"initial_mean": 3})


def test_the_key_is_not_passed_to_sb3():
    config = resolve_config("sac", V0, overrides={"initial_mean": "analytic"})
    assert "initial_mean" not in algo_kwargs("sac", config.hyperparams)


def test_sac_initial_log_std_sets_its_gaussian_for_any_observation():
    import torch

    _, model, venv = new_model("sac", V0, initial_mean="analytic", initial_log_std=-4.0)
    observations = torch.as_tensor(np.random.default_rng(2).normal(
        scale=3.0, size=(50, *venv.observation_space.shape)).astype(np.float32))
    with torch.no_grad():
        _, log_std, _ = model.actor.get_action_dist_params(observations)
    np.testing.assert_allclose(log_std.numpy(), -4.0)
    design = baseline_policy("analytic", env_config(V0, {})).action
    actions, _ = model.predict(observations.numpy(), deterministic=False)
    deviation = np.abs(actions - design)
    assert 0 < deviation.max() < 0.1  # std e^-4 = 0.018 before the tanh
    _, plain, _ = new_model("sac", V0, initial_mean="analytic")  # SB3's own std: ~0.6
    wide = np.abs(plain.predict(observations.numpy(), deterministic=False)[0] - design)
    assert wide.max() > 0.5


def test_initial_log_std_is_refused_where_it_does_not_apply():
    with pytest.raises(ValueError, match=r"initial_log_std is for SAC without gSDE.*'ppo'"):
        resolve_config("ppo", V0, overrides={"initial_log_std": -4.0})
    with pytest.raises(ValueError, match=r"initial_log_std is for SAC without gSDE.*use_sde True"):
        resolve_config("sac", V0, overrides={"initial_log_std": -4.0, "use_sde": True})
    with pytest.raises(ValueError, match=r"initial_log_std must be a finite number.*'low'"):
        resolve_config("sac", V0, overrides={"initial_log_std": "low"})


@pytest.mark.parametrize("warmup", [1000, 0])
def test_sac_actor_warmup_freezes_the_actor_while_the_critics_learn(tmp_path, warmup):
    import torch
    from stable_baselines3 import SAC

    from pih_gym.training.run import train

    hp = {"buffer_size": 1000, "learning_starts": 8, "batch_size": 16, "train_freq": 1,
          "gradient_steps": 1, "initial_mean": "analytic", "initial_log_std": -4.0,
          "actor_warmup_steps": warmup, **SMALL}
    config = resolve_config("sac", V0, overrides=hp, n_envs=1, total_timesteps=64,
                            env_kwargs={"max_episode_s": 0.5}, layout="subproc", eval_freq=0,
                            checkpoint_freq=64)
    train(config, tmp_path / "run", argv=["test"], progress_bar=False, verbose=0)
    model = SAC.load(str(tmp_path / "run" / "model.zip"), device="cpu")
    fresh = _model(config, DummyVecEnv([lambda: gym.make(V0, max_episode_s=0.5)]), None, 0)

    def same(a, b) -> bool:
        return all(torch.equal(x, y) for x, y in zip(a.parameters(), b.parameters(), strict=True))

    assert model.num_timesteps == 64
    assert not same(model.critic, fresh.critic)  # the critics learned in both runs
    assert all(p.requires_grad for p in model.actor.parameters())  # trainable once saved
    design = baseline_policy("analytic", env_config(V0, {})).action
    if warmup:  # 64 steps < 1000: the actor is the warm start, bit for bit
        assert same(model.actor, fresh.actor)
        assert torch.count_nonzero(model.actor.mu.weight) == 0
        np.testing.assert_allclose(np.tanh(model.actor.mu.bias.detach().numpy()), design,
                                   atol=1e-6)
        np.testing.assert_array_equal(model.actor.log_std.bias.detach().numpy(), -4.0)
    else:  # 56 updates moved it
        assert not same(model.actor, fresh.actor)
        assert torch.count_nonzero(model.actor.mu.weight) > 0


def test_actor_warmup_is_refused_by_name_where_it_does_not_apply():
    with pytest.raises(ValueError, match=r"actor_warmup_steps is for SAC.*'ppo'"):
        resolve_config("ppo", V0, overrides={"actor_warmup_steps": 1000})
    with pytest.raises(ValueError, match=r"actor_warmup_steps must be an integer >= 0.*-5"):
        resolve_config("sac", V0, overrides={"actor_warmup_steps": -5})
