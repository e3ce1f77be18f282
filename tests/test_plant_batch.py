"""PlantBatch reads and steps N plants as each one alone, bit for bit; the wrist noise comes
from the plant's generator one 6-value draw per reading, in order, across noise blocks."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from pih_gym.config import SceneConfig, SensorConfig
from pih_gym.sim.batch import PlantBatch
from pih_gym.sim.plant import NOISE_BLOCK_READINGS, Plant

NOISY = SensorConfig(force_noise_std_n=0.5, torque_noise_std_nm=0.01)


#: Wrist gears with free play: the plant's sub-steps go one at a time, each after a slip step.
GEARED = SceneConfig(wrist_gear_stiffness_nm_rad=(8.1e3, 8.1e3), wrist_gear_lost_motion_rad=2.9e-4)


def _plants(n: int, seed: int = 5, scene: SceneConfig | None = None) -> list[Plant]:
    return [Plant(scene or SceneConfig(), NOISY, seed=seed + i) for i in range(n)]


def test_wrist_noise_is_one_draw_per_reading_in_order_across_blocks_and_seeded_resets():
    std = np.array([0.5, 0.5, 0.5, 0.01, 0.01, 0.01])
    plant = Plant(SceneConfig(), SensorConfig(force_noise_std_n=0.0, torque_noise_std_nm=0.0))
    noiseless = plant.wrist_reading()
    plant.set_sensor_errors(std, np.zeros(6))
    plant.reset(seed=7)
    reference = np.random.default_rng(7)
    def read(k: int) -> np.ndarray:  # both reading paths draw from the same stream
        if k % 2:
            return plant.wrist_reading()
        q, v, r = np.empty(6), np.empty(6), np.empty(6)
        plant.read_robot_interface(q, v, r)
        return r

    for k in range(2 * NOISE_BLOCK_READINGS + 9):  # two refills of the block
        got = read(k)
        np.testing.assert_allclose(got - noiseless, std * reference.standard_normal(6),
                                   rtol=0, atol=1e-12, err_msg=f"reading {k}")
    plant.reset(seed=3)  # a seeded reset starts the new generator's stream
    np.testing.assert_allclose(plant.wrist_reading() - noiseless,
                               std * np.random.default_rng(3).standard_normal(6), atol=1e-12)


@pytest.mark.parametrize("scene", [SceneConfig(), GEARED], ids=["rigid", "geared"])
def test_batch_reads_and_steps_each_plant_bitwise_as_alone_with_changing_activity(scene):
    n, ticks = 3, 3 * NOISE_BLOCK_READINGS // 2
    alone, batched = _plants(n, scene=scene), _plants(n, scene=scene)
    batch = PlantBatch().bind(batched)
    rng = np.random.default_rng(0)
    q, v, reading = (np.zeros((n, 6)) for _ in range(3))
    qa, va, ra = (np.zeros(6) for _ in range(3))
    diverged = np.zeros(n, dtype=bool)
    for t in range(ticks):
        active = rng.random(n) < 0.7
        index = [int(i) for i in np.flatnonzero(active)]
        batch.read_robot_interface(active, q, v, reading)
        torques = rng.uniform(-30.0, 30.0, (n, 6))
        assert not batch.step(torques, active, index, diverged)
        for i in index:
            alone[i].read_robot_interface(qa, va, ra)
            np.testing.assert_array_equal(q[i], qa, err_msg=f"tick {t} plant {i}")
            np.testing.assert_array_equal(v[i], va)
            np.testing.assert_array_equal(reading[i], ra)
            assert alone[i].step(torques[i])
    for a, b in zip(alone, batched, strict=True):
        np.testing.assert_array_equal(a.data.qpos, b.data.qpos)
        np.testing.assert_array_equal(a.model.qpos_spring, b.model.qpos_spring)  # the slip
        np.testing.assert_array_equal(a.data.qvel, b.data.qvel)
        np.testing.assert_array_equal(a.data.ctrl, b.data.ctrl)  # saturated alike
        assert a.time_s == b.time_s


def test_a_diverging_plant_is_flagged_and_restored_the_others_step_on(monkeypatch):
    import mujoco

    plants = _plants(3)
    batch = PlantBatch().bind(plants)
    blown = plants[1].data
    real_step = mujoco.mj_step

    def step(model, data, nstep=1):
        real_step(model, data, nstep)
        if data is blown:
            data.qvel[2] = np.nan

    monkeypatch.setattr(mujoco, "mj_step", step)  # the module the plants step with
    active = np.ones(3, dtype=bool)
    diverged = np.zeros(3, dtype=bool)
    before = [p.data.qpos.copy() for p in plants]
    assert batch.step(np.zeros((3, 6)), active, [0, 1, 2], diverged)
    assert diverged.tolist() == [False, True, False]
    assert plants[1].diverged and not plants[0].diverged and not plants[2].diverged
    np.testing.assert_array_equal(plants[1].data.qpos, before[1])  # the saved state
    assert np.all(np.isfinite(plants[1].data.qvel))
    assert not np.array_equal(plants[0].data.qpos, before[0])  # stepped
    diverged[:] = False
    assert batch.step(np.zeros((3, 6)), active, [0, 1, 2], diverged)  # stays diverged
    assert diverged.tolist() == [False, True, False]


def test_non_finite_torques_raise_naming_the_plant_and_step_nothing():
    plants = _plants(2)
    batch = PlantBatch().bind(plants)
    torques = np.zeros((2, 6))
    torques[1, 4] = np.nan
    before = plants[0].data.qpos.copy()
    with pytest.raises(ValueError, match=r"plant 1 .*nan"):
        batch.step(torques, np.ones(2, dtype=bool), [0, 1], np.zeros(2, dtype=bool))
    np.testing.assert_array_equal(plants[0].data.qpos, before)


def test_rebinds_to_other_plants_and_after_pickling():
    p1, p2, p3 = _plants(3)
    batch = PlantBatch().bind([p1, p2])
    assert batch.bind([p1, p2]) is batch and batch.plants == [p1, p2]
    batch.bind([p1, p3])
    start = p3.data.qpos.copy()
    batch.step(np.full((2, 6), 5.0), np.ones(2, dtype=bool), [0, 1], np.zeros(2, dtype=bool))
    assert not np.array_equal(p3.data.qpos, start)  # the new plant moved, not p2
    copy = pickle.loads(pickle.dumps(batch))
    assert copy.plants == []  # views are not pickled; bound again on use
    q, v, r = (np.zeros((1, 6)) for _ in range(3))
    copy.bind([p2]).read_robot_interface(np.ones(1, dtype=bool), q, v, r)
    np.testing.assert_array_equal(q[0], p2.data.qpos)
