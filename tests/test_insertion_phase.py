"""The insertion phase (``insertion_depth_m``, v2's reading of the paper's experiment): the
search press ΔL no longer decides how deep the peg is driven.

* at ΔL = 5 mm one command cannot reach the 10 mm success depth; with the insertion phase the
  drop-in is detected from the encoders and the command goes on to 20 mm, and the peg inserts;
* a peg resting on the plate never triggers it, and its command stays at ΔL;
* the command is continuous at the switch and moves at the approach speed, never above ΔL;
* ``insertion_stiffness="diagonal"`` drops the cross terms after the drop-in only;
* a batch steps insertion phases bit for bit as the envs alone;
* bad values are refused by name.
"""

from __future__ import annotations

import numpy as np
import pytest

from pih_gym.envs.config import PegInHoleConfig
from pih_gym.envs.peg_in_hole import PegInHoleEnv
from pih_gym.envs.registry import env_config
from pih_gym.envs.vector import BatchedPegInHole
from pih_gym.policies import load_policy

V1 = "pih_gym/PegInHole-v1"  # machined parts: the edge breaks guide a centred peg in

#: The design's wide cross terms need v2's action range (readings.md).
WIDE = {"coupling_range": 20000.0}
PHASE = {**WIDE, "insertion_depth_m": 0.020, "command_depth_m": 0.005}


def _env(**kwargs) -> PegInHoleEnv:
    """A v1 env (machined parts) with ``kwargs`` on top."""
    return PegInHoleEnv(env_config(V1, kwargs))


def _run(env: PegInHoleEnv, policy, offset_m, seconds: float, seed: int = 3):
    """Run ``seconds`` of an episode; returns the last info and the per-step (time,
    commanded z above the surface, inserting) rows."""
    obs, info = env.reset(seed=seed, options={"hole_offset": offset_m})
    surface = env.config.scene.nominal_hole_position_m[2]
    rows = []
    for _ in range(round(seconds / env.dt)):
        action, _ = policy.predict(obs, deterministic=True)
        obs, _, terminated, truncated, info = env.step(action)
        rows.append((info["sim_time_s"], env.commanded_tip_position()[2] - surface,
                     env.inserting))
        if terminated or truncated:
            break
    return info, rows


def test_a_light_press_inserts_only_with_the_insertion_phase():
    one_command = _env(**WIDE, command_depth_m=0.005, max_episode_s=6.0)
    info, rows = _run(one_command, load_policy("analytic", one_command), (0.0, 0.0), 6.0)
    assert not info["is_success"] and info["drop_in_time_s"] is None
    assert 0.003 < info["insertion_depth_m"] < 0.0055  # held near ΔL, short of 10 mm
    assert rows[-1][1] == pytest.approx(-0.005)

    phased = _env(**PHASE, max_episode_s=6.0)
    info, rows = _run(phased, load_policy("analytic", phased), (0.0, 0.0), 6.0)
    assert info["is_success"]
    drop = info["drop_in_time_s"]
    assert drop is not None and 0.5 < drop < info["insertion_time_s"]
    # Detected within two agent steps of the true tip passing 1 mm below the surface.
    assert phased.inserting


def test_the_command_is_continuous_at_the_switch_and_goes_on_at_the_approach_speed():
    env = _env(**PHASE, max_episode_s=4.0, success_depth_m=0.019)
    _, rows = _run(env, load_policy("analytic", env), (0.0, 0.0), 4.0)
    z = np.array([r[1] for r in rows])
    inserting = np.array([r[2] for r in rows])
    switch = int(np.argmax(inserting))
    assert inserting[switch] and not inserting[switch - 1]
    speed = env.config.approach_speed_m_s * env.dt
    steps = np.diff(z)
    # Down at the approach speed, or held at the end of a leg: no jump at the switch.
    assert np.all(steps <= 1e-12) and np.all(steps >= -speed - 1e-9)
    assert -0.020 - 1e-9 <= z.min() < -0.010  # past the search press, to the insertion's


def test_a_peg_resting_on_the_plate_stays_in_its_search():
    env = _env(**PHASE, action_mode="offdiag+diag", max_episode_s=3.0)
    info, rows = _run(env, load_policy("rcc", env), (0.005, 0.005), 3.0)
    assert not info["is_success"] and info["drop_in_time_s"] is None
    assert not any(r[2] for r in rows)
    assert rows[-1][1] == pytest.approx(-0.005)


def test_the_insertion_command_is_never_above_the_search_press():
    """ΔL = 30 mm is deeper than the insertion command: the drop-in changes nothing, the
    command goes on down as the one approach would."""
    env = _env(**WIDE, insertion_depth_m=0.020, command_depth_m=0.030, max_episode_s=3.0,
               success_depth_m=0.015)
    _, rows = _run(env, load_policy("analytic", env), (0.0, 0.0), 3.0)
    assert any(r[2] for r in rows)
    start, speed = env.config.start_height_m, env.config.approach_speed_m_s
    for t, z, _ in rows:
        assert z == pytest.approx(max(start - speed * t, -0.030), abs=1e-6)


def test_the_diagonal_in_the_hole_drops_the_cross_terms_after_the_drop_in_only():
    env = _env(**PHASE, insertion_stiffness="diagonal", max_episode_s=3.0)
    policy = load_policy("analytic", env)
    obs, _ = env.reset(seed=1, options={"hole_offset": (0.0, 0.0)})
    before = after = None
    for _ in range(60):
        action, _ = policy.predict(obs, deterministic=True)
        obs, _, terminated, _, _ = env.step(action)
        k = env.loop.controller.stiffness
        if env.inserting and after is None:
            after = "next"
        elif after == "next":
            after = k.copy()
            break
        else:
            before = k.copy()
        if terminated:
            break
    assert before is not None and isinstance(after, np.ndarray)
    assert abs(before[1, 3]) > 5000  # the design's cross term during the search
    np.testing.assert_array_equal(after, np.diag(np.diag(before)))


def test_a_batch_steps_insertion_phases_bit_for_bit_as_the_envs_alone():
    kwargs = {**PHASE, "command_depth_m": 0.010, "insertion_stiffness": "diagonal",
              "max_episode_s": 2.0,
              "hole_offset_half_range_m": 0.0}
    n, seed = 2, 5
    config = env_config(V1, kwargs)
    batch = BatchedPegInHole(n, config)
    singles = [PegInHoleEnv(config) for _ in range(n)]
    obs, _ = batch.reset(seed=seed)
    for i, env in enumerate(singles):
        o, _ = env.reset(seed=seed + i)
        np.testing.assert_array_equal(obs[i], o)
    policy = load_policy("analytic", singles[0])
    action, _ = policy.predict(obs[0])
    dropped = np.zeros(n, dtype=bool)
    for _ in range(30):
        actions = np.tile(action, (n, 1))
        obs, rewards, terminated, truncated, info = batch.step(actions)
        for i, env in enumerate(singles):
            o, r, te, tr, inf = env.step(action)
            np.testing.assert_array_equal(obs[i], o)
            assert rewards[i] == r and terminated[i] == te and truncated[i] == tr
            assert info["drop_in_time_s"][i] == inf["drop_in_time_s"]
            dropped[i] |= inf["drop_in_time_s"] is not None
            assert not (te or tr)  # no autoreset within the compared steps
    assert dropped.all()  # both rows switched phase within the compared steps


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"insertion_depth_m": 0.010}, "insertion_depth_m=0.01 must exceed success_depth_m"),
    ({"insertion_depth_m": -0.02}, "insertion_depth_m"),
    ({"insertion_depth_m": 0.02, "drop_in_depth_m": 0.012}, "drop_in_depth_m=0.012"),
    ({"insertion_stiffness": "diagonal"}, "needs an insertion phase"),
    ({"insertion_depth_m": 0.02, "insertion_stiffness": "soft"}, "'soft'"),
    ({"design_delta_set_m": 0.0}, "design_delta_set_m"),
])
def test_bad_insertion_settings_are_refused_by_name(kwargs, match):
    with pytest.raises(ValueError, match=match):
        PegInHoleConfig.from_kwargs(**kwargs)
