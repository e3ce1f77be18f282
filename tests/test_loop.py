"""The one tick path: a loop alone is the row of a batch of one, the envs are built on loop
rows (a vector env's on the rows of one batch), and the batched vertical command is the
class's, bit for bit."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from pih_gym.config import SceneConfig
from pih_gym.control.trajectory import VerticalApproach, vertical_approach_commands
from pih_gym.envs.peg_in_hole import PegInHoleEnv
from pih_gym.envs.vector import BatchedPegInHole
from pih_gym.loop import BatchedLoop, ClosedLoop

SHORT = {"max_episode_s": 0.3}


def test_single_env_is_a_batch_of_one_and_vector_envs_rows_of_one_batch():
    env = PegInHoleEnv(**SHORT)
    assert env.loop.batch.num_envs == 1 and env.loop.batch.rows == [env.loop]
    assert env.loop.controller is env.loop.batch.controller.controllers[0]
    venv = BatchedPegInHole(3, **SHORT)
    for i, e in enumerate(venv.envs):
        assert e.loop is venv.loop.rows[i] and e.loop.index == i
        assert e.loop.controller is venv.loop.controller.controllers[i]
        assert e.loop.plant is venv.loop.plants[i]
    venv.close()
    env.close()


def test_commanded_tip_position_is_the_approach_at_the_episode_time():
    env = PegInHoleEnv(**SHORT)
    cfg = env.config
    start = np.array(cfg.scene.nominal_hole_position_m) + np.array([0.0, 0.0, cfg.start_height_m])
    np.testing.assert_array_equal(env.commanded_tip_position(), start)  # before a reset
    assert env.approach is None
    env.reset(seed=0)
    approach = env.approach
    assert env.episode_start_s == env.loop.time_s  # time 0 of the approach: after the tare
    np.testing.assert_array_equal(env.commanded_tip_position(), approach.start_position)
    for _ in range(3):
        _, _, _, _, info = env.step(np.zeros(env.action_space.shape, np.float32))
        command = env.commanded_tip_position()
        np.testing.assert_array_equal(command, approach(info["sim_time_s"]).position)
    assert command[2] < approach.start_position[2]  # moving down
    env.close()


def test_batched_vertical_command_equals_the_class_bitwise():
    rng = np.random.default_rng(0)
    n, ts = 5, 0.001
    approaches = [VerticalApproach(rng.normal(size=3), np.eye(3), float(rng.normal()),
                                   float(rng.uniform(0, 0.03)), float(rng.uniform(0.001, 0.02)),
                                   float(rng.uniform(0, 0.3))) for _ in range(n)]
    start_s = rng.uniform(0, 0.2, n)
    arrays = [np.array([getattr(a, name) for a in approaches])
              for name in ("final_z_m", "speed_m_s", "hold_s")]
    start_z = np.array([a.start_position[2] for a in approaches])
    pos, twist = np.zeros((n, 3)), np.zeros((n, 6))
    for tick in (0, 1, 150, 400, 1234, 5000):
        ticks = np.full(n, tick, dtype=np.int64)
        vertical_approach_commands(np.ones(n, bool), ticks, ts, start_s, start_z, *arrays,
                                   pos, twist)
        for i, a in enumerate(approaches):
            expected = a(tick * ts - start_s[i])
            assert pos[i, 2] == expected.position[2] and twist[i, 2] == expected.twist[2]


def test_a_loop_row_pickles_with_its_batch():
    loop = ClosedLoop.alone(SceneConfig(), seed=1)
    start, rotation = loop.start_pose()
    loop.set_approach(VerticalApproach(start, rotation, 0.0), 0.0)
    loop.run(5)
    copy = pickle.loads(pickle.dumps(loop))
    assert copy.ticks == 5 and copy.batch.rows[0] is copy
    copy.run(3)
    assert copy.ticks == 8 and loop.ticks == 5
    assert copy.batch.plants == [copy.plant] and copy.plant is not loop.plant
    assert copy.plant.time_s == pytest.approx(copy.time_s)  # the copy's own plant stepped


def test_run_refuses_rows_without_an_approach_and_envs_a_loop_of_another_config():
    batch = BatchedLoop.build(2)
    with pytest.raises(RuntimeError, match=r"\[1\]"):
        batch.run(1, np.array([False, True]))
    other = ClosedLoop.alone(SceneConfig(peg_diameter_m=0.03))
    with pytest.raises(ValueError, match="loop"):
        PegInHoleEnv(loop=other)
