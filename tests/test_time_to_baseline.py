"""Time for a training run to reach a baseline's success rate on the training distribution."""

import json

import numpy as np
import pytest


def _monitor(path, t_start, episodes):
    """An SB3 Monitor file: ``episodes`` = [(return, length, t since start, success)]."""
    path.parent.mkdir(parents=True, exist_ok=True)
    lines = ["#" + json.dumps({"t_start": t_start, "env_id": "x"}), "r,l,t,is_success"]
    lines += [f"{r},{length},{t},{ok}" for r, length, t, ok in episodes]
    path.write_text("\n".join(lines) + "\n")


def test_wilson_interval_matches_the_textbook_values():
    from pih_gym.training.time_to_baseline import wilson_interval

    assert wilson_interval(5, 10) == pytest.approx((0.2366, 0.7634), abs=1e-4)
    assert wilson_interval(0, 10) == pytest.approx((0.0, 0.2775), abs=1e-4)
    assert wilson_interval(10, 10) == pytest.approx((0.7225, 1.0), abs=1e-4)
    with pytest.raises(ValueError, match="trials must be >= 1, got 0"):
        wilson_interval(0, 0)


def test_time_to_rate_is_the_first_full_window_at_the_rate(tmp_path):
    from pih_gym.training.curves import load_curves
    from pih_gym.training.time_to_baseline import time_to_rate

    # invocation 1: 6 failures then successes, 10 s per 100-step episode; two env files
    _monitor(tmp_path / "logs/run_1/train_0.monitor.csv", 1000.0,
             [(0, 100, 10.0 * (i + 1), i >= 6) for i in range(10)])
    _monitor(tmp_path / "logs/run_1/train_1.monitor.csv", 1001.0,
             [(0, 100, 10.0 * (i + 1) + 4, False) for i in range(2)])
    (tmp_path / "command.json").write_text(json.dumps({"invocations": [{"start_timesteps": 0}]}))
    curves = load_curves(tmp_path)
    assert curves.train_wall_s[0] == 10.0 and curves.train_wall_s[-1] == 100.0
    assert np.all(np.diff(curves.train_wall_s) >= 0)
    # episodes by end time: 10, 15, 20, 25, 30, 40, 50, 60 s fail, 70, 80, 90, 100 s insert
    result = time_to_rate(tmp_path, 0.5, window=4)
    assert (result.episodes, result.agent_steps, result.wall_s) == (10, 1000, 80.0)
    assert result.final_rolling_success == 1.0 and result.run_agent_steps == 1200
    never = time_to_rate(tmp_path, 1.01, window=4)
    assert never.wall_s is None and never.agent_steps is None
    # a full window is required: 4 of 12 episodes at window 12, no full window of 13
    assert time_to_rate(tmp_path, 0.33, window=12).agent_steps == 1200
    assert time_to_rate(tmp_path, 0.0, window=13).agent_steps is None


def test_a_resumed_run_lays_its_invocations_end_to_end(tmp_path):
    from pih_gym.training.curves import load_curves

    _monitor(tmp_path / "logs/run_1/train_batched.monitor.csv", 50.0,
             [(0, 10, 5.0, False), (0, 10, 8.0, True)])
    _monitor(tmp_path / "logs/run_2/train_batched.monitor.csv", 9000.0,  # resumed much later
             [(0, 10, 3.0, True)])
    (tmp_path / "command.json").write_text(json.dumps(
        {"invocations": [{"start_timesteps": 0}, {"start_timesteps": 20}]}))
    curves = load_curves(tmp_path)
    np.testing.assert_array_equal(curves.train_wall_s, [5.0, 8.0, 11.0])
    np.testing.assert_array_equal(curves.train_timesteps, [10, 20, 30])


def test_baseline_training_success_runs_the_baseline_on_seeded_resets():
    from pih_gym.training.time_to_baseline import baseline_training_success

    kwargs = {"max_episode_s": 0.5}
    first = baseline_training_success("analytic", "pih_gym/PegInHole-v0", kwargs, 2, seed=7,
                                      processes=1)
    assert first["episodes"] == 2 and first["seeds"] == [7, 8]
    assert first["successes"] == 0  # 0.5 s is too short to insert
    assert 0 <= first["peak_force_n"]["median"] <= first["peak_force_n"]["max"] < 1e3
    assert first["env_kwargs"]["max_episode_s"] == 0.5
    again = baseline_training_success("analytic", "pih_gym/PegInHole-v0", kwargs, 2, seed=7,
                                      processes=2)
    assert again == first
    with pytest.raises(ValueError, match=r"'runs/model\.zip' is not a baseline policy"):
        baseline_training_success("runs/model.zip", "pih_gym/PegInHole-v0", kwargs, 1)
    with pytest.raises(ValueError, match="episodes must be an integer >= 1, got 0"):
        baseline_training_success("analytic", "pih_gym/PegInHole-v0", kwargs, 0)
