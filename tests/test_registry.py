"""The env registry: ids defined once, one env id → config function, and the episode horizon
of ``gymnasium.make`` following the config's ``max_episode_s``."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.wrappers import TimeLimit

import pih_gym
from pih_gym.envs import registry
from pih_gym.envs.config import PegInHoleConfig
from pih_gym.envs.registry import ENV_IDS, PEG_ENV_IDS, env_config, env_id_for_peg

V0, V30 = "pih_gym/PegInHole-v0", "pih_gym/PegInHole30-v0"
V1, V1_30 = "pih_gym/PegInHole-v1", "pih_gym/PegInHole30-v1"
V2, V2_30 = "pih_gym/PegInHole-v2", "pih_gym/PegInHole30-v2"


def _time_limits(env: gym.Env) -> list[int]:
    """The step limit of every TimeLimit in the wrapper chain, outermost first."""
    limits = []
    while isinstance(env, gym.Wrapper):
        if isinstance(env, TimeLimit):
            limits.append(env._max_episode_steps)
        env = env.env
    return limits


def _steps_until_done(env: gym.Env) -> tuple[int, bool, bool]:
    """Hold the zero action until the episode ends: (steps, terminated, truncated)."""
    env.reset(seed=0)
    action = np.zeros(env.action_space.shape, np.float32)
    for step in range(1, 100_000):
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            return step, terminated, truncated
    raise AssertionError("the episode never ended")


# ----------------------------------------------------------------------------- ids
def test_ids_are_defined_once_and_registered():
    assert pih_gym.ENV_IDS is registry.ENV_IDS
    assert ENV_IDS == (V0, V30, V1, V1_30, V2, V2_30) == tuple(registry.ENV_VARIANTS)
    assert PEG_ENV_IDS == {20: V2, 30: V2_30}  # the default version: 2
    for env_id in ENV_IDS:
        spec = gym.spec(env_id)
        assert spec.entry_point == registry.ENTRY_POINT
        assert spec.max_episode_steps is None  # the horizon comes from each env's config
        assert spec.kwargs == dict(registry.ENV_VARIANTS[env_id])


def test_register_envs_is_idempotent():
    before = {env_id: gym.spec(env_id) for env_id in ENV_IDS}
    registry.register_envs()
    assert {env_id: gym.spec(env_id) for env_id in ENV_IDS} == before


@pytest.mark.parametrize(("peg_mm", "version", "env_id", "diameter_m", "clearance_m"),
                         [(20, 0, V0, 0.020, 40e-6), (30, 0, V30, 0.030, 420e-6),
                          (20, 1, V1, 0.020, 40e-6), (30, 1, V1_30, 0.030, 420e-6),
                          (20, 2, V2, 0.020, 40e-6), (30, 2, V2_30, 0.030, 420e-6)])
def test_peg_map_and_env_config_give_the_papers_pegs(peg_mm, version, env_id, diameter_m,
                                                      clearance_m):
    assert env_id_for_peg(peg_mm, version) == env_id
    assert registry.peg_for_env_id(env_id) == peg_mm
    assert registry.version_of_env_id(env_id) == version
    scene = env_config(env_id).scene
    assert (scene.peg_diameter_m, scene.clearance_m) == (diameter_m, clearance_m)


def test_the_default_version_is_2_and_bad_versions_are_refused_by_name():
    assert env_id_for_peg(20) == V2 and env_id_for_peg(30, None) == V2_30
    for bad in (3, -1, True):
        with pytest.raises(ValueError, match=f"env version.*got {bad!r}"):
            env_id_for_peg(20, bad)


@pytest.mark.parametrize(("v1", "v2"), [(V1, V2), (V1_30, V2_30)])
def test_v2_is_v1_with_the_experiment_s_readings_and_nothing_else(v1, v2):
    """v2 = v1's parts + the pre-registered readings (``docs/fidelity/readings.md``) + the
    fitted ΔL: every other config field equal, so v1's episodes reproduce on
    ``gymnasium.make(v2, **v1's values)``."""
    readings = dict(registry.V2_READINGS)
    assert set(readings) == {"insertion_depth_m", "design_delta_set_m",
                             "action.residual_delta_set_m", "action.coupling_range",
                             "command_depth_m"}
    assert env_config(v2) == env_config(v1, readings)
    assert env_config(v2) != env_config(v1)
    config = env_config(v2)
    assert config.insertion_depth_m == 0.020 and config.insertion_stiffness == "policy"
    assert config.design_delta_set_m == pytest.approx(0.005 * np.sqrt(2.0), rel=1e-12)
    assert config.action.coupling_range == 20000.0
    assert 0.005 <= config.command_depth_m <= 0.030  # one of the pre-registered candidates
    assert round(config.command_depth_m * 1e3, 6) in (5.0, 10.0, 15.0, 20.0, 30.0)
    old = env_config(v1)  # v1 keeps v0's one reading of each
    assert (old.command_depth_m, old.insertion_depth_m, old.design_delta_set_m) == \
        (0.020, None, 0.005)


def test_env_config_is_what_gymnasium_make_builds():
    kwargs = {"friction": 0.25, "action_mode": "paper", "max_episode_s": 2.0}
    for env_id in ENV_IDS:
        env = gym.make(env_id, **kwargs)
        assert env.unwrapped.config == env_config(env_id, kwargs)
        env.close()
    assert env_config(V0) == PegInHoleConfig()
    assert env_config(V0, None) == env_config(V0, {})


def test_unknown_id_and_peg_are_refused_listing_the_known_ones():
    with pytest.raises(ValueError, match="'pih_gym/PegInHole25-v0'") as error:
        env_config("pih_gym/PegInHole25-v0")
    assert all(env_id in str(error.value) for env_id in ENV_IDS)
    for bad in (25, "20", True):
        with pytest.raises(ValueError, match=r"\[20, 30\]"):
            env_id_for_peg(bad)


def test_entry_point_exposes_the_envs_render_modes():
    from pih_gym.envs.peg_in_hole import PegInHoleEnv

    assert registry.make_peg_in_hole.metadata is PegInHoleEnv.metadata


# ----------------------------------------------------------------------------- horizon
@pytest.mark.parametrize(("max_episode_s", "steps"), [(15.0, 300), (60.0, 1200), (0.4, 8)])
def test_spec_horizon_is_the_configs(max_episode_s, steps):
    env = gym.make(V0, max_episode_s=max_episode_s)
    assert env.unwrapped.config.max_episode_steps == steps
    assert env.spec.max_episode_steps == steps
    assert _time_limits(env) == []  # the env truncates itself; no limit cuts it short
    again = gym.make(env.spec)  # a spec re-made gives the same horizon, one TimeLimit of it
    assert again.spec.max_episode_steps == steps and _time_limits(again) == [steps]
    env.close()
    again.close()


def test_make_runs_past_the_default_step_count_when_max_episode_s_asks():
    # 1 tick per agent step: 0.35 s is 350 steps, more than the 300 the old fixed registration
    # cut every episode at; the peg (2 mm up, 5 mm/s) never reaches the plate, so it truncates.
    env = gym.make(V0, control_steps_per_action=1, max_episode_s=0.35)
    assert _steps_until_done(env) == (350, False, True)
    assert env.spec.max_episode_steps == 350
    env.close()


def test_short_horizon_truncates_at_its_step_and_max_episode_steps_only_shortens():
    env = gym.make(V0, max_episode_s=0.4)
    assert _steps_until_done(env) == (8, False, True)
    env.close()
    env = gym.make(V0, max_episode_s=0.4, max_episode_steps=5)
    assert _steps_until_done(env) == (5, False, True)
    assert env.spec.max_episode_steps == 5
    env.close()


# ----------------------------------------------------------------------------- peg ↔ clearance
def test_the_30mm_peg_on_v0_is_the_30mm_env_and_the_20mm_peg_on_v30_the_20mm_env():
    thirty = gym.make(V0, peg_diameter_m=0.030)
    assert thirty.unwrapped.config == env_config(V30)
    assert thirty.unwrapped.config.scene.clearance_m == 420e-6  # not the 20 mm peg's 40 µm
    twenty = gym.make(V30, peg_diameter_m=0.020)
    assert twenty.unwrapped.config == env_config(V0)
    custom = gym.make(V0, peg_diameter_m=0.030, clearance_m=100e-6)
    assert custom.unwrapped.config.scene.clearance_m == 100e-6
    for env in (thirty, twenty, custom):
        env.close()
    with pytest.raises(ValueError, match=r"0\.025.*give its clearance_m"):
        gym.make(V0, peg_diameter_m=0.025)


def test_env_made_from_a_config_and_keywords_keeps_the_configs_peg():
    from pih_gym.envs.peg_in_hole import PegInHoleEnv

    env = PegInHoleEnv(env_config(V30, {"filter_cutoff_hz": 15.0}), friction=0.2)
    assert env.config == env_config(V30, {"filter_cutoff_hz": 15.0, "friction": 0.2})
    env.close()


def test_v2_s_press_is_the_committed_fit():
    """The registry's ΔL is ``docs/fidelity/readings_map/fit.json``'s, and that fit follows its
    pre-registered rule (most insertions; a tie to the candidate nearest 20 mm, then deeper)
    on the committed calibration counts."""
    import json
    from pathlib import Path

    fit = json.loads((Path(__file__).resolve().parents[1] /
                      "docs/fidelity/readings_map/fit.json").read_text())
    assert registry.V2_COMMAND_DEPTH_M == fit["fitted_press_mm"] * 1e-3
    candidates = fit["candidates"]
    assert [c["press_mm"] for c in candidates] == [5.0, 10.0, 15.0, 20.0, 30.0]
    assert all(c["episodes"] == 45 for c in candidates)
    best = max(candidates, key=lambda c: (c["inserted"], -abs(c["press_mm"] - 20.0),
                                          c["press_mm"]))
    assert best["press_mm"] == fit["fitted_press_mm"]
