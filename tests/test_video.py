"""``pih-gym video``: one episode to a video file, frame by frame as the episode runs."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest

from pih_gym.video import main, record_episode

imageio = pytest.importorskip("imageio.v3")


@pytest.mark.parametrize("suffix", [".gif", ".mp4"])
@pytest.mark.slow  # renders and encodes
def test_episode_video_has_a_frame_per_agent_step_pair(tmp_path, suffix):
    if suffix == ".mp4" and importlib.util.find_spec("imageio_ffmpeg") is None:
        pytest.skip("the video extra (imageio-ffmpeg) is not installed")
    # 0.3 s at the 0.05 s agent period: 6 agent steps, a frame every 2 → reset + 3 frames.
    result = record_episode("analytic", 20, (0.0, 5.0), tmp_path / f"episode{suffix}",
                            env_kwargs={"max_episode_s": 0.3}, frame_every=2)
    assert result.path.is_file()
    assert result.frames == 4
    frames = imageio.imread(result.path, index=None)
    assert frames.shape[0] == result.frames
    assert frames.shape[1:3] == (560, 1280)
    # the camera half is not blank, and frames change as the peg moves down
    assert frames[-1, :, :640].std() > 10
    assert np.abs(frames[-1].astype(int) - frames[0].astype(int)).mean() > 0.5
    assert not result.success
    assert 4.0 < result.final_lateral_error_mm < 6.0


def test_video_refuses_bad_input(tmp_path):
    with pytest.raises(ValueError, match=r"mp4 or \.gif"):
        record_episode("analytic", 20, (0.0, 0.0), tmp_path / "episode.avi",
                       env_kwargs={"max_episode_s": 0.1})
    with pytest.raises(ValueError, match="offset_mm"):
        record_episode("analytic", 20, (np.nan, 0.0), tmp_path / "episode.gif")
    with pytest.raises(ValueError, match="frame_every"):
        record_episode("analytic", 20, (0.0, 0.0), tmp_path / "episode.gif", frame_every=0)


def test_video_cli_prints_the_outcome(tmp_path, capsys):
    out = tmp_path / "cli.gif"
    assert main(["--offset-mm", "0", "0", "--env-kwargs", "max_episode_s=0.1",
                 "--out", str(out)]) == 0
    assert out.is_file()
    assert "frames; not inserted" in capsys.readouterr().out


def test_gymnasium_record_video_works_with_the_video_extra(tmp_path):
    pytest.importorskip("moviepy")
    import gymnasium as gym

    import pih_gym  # noqa: F401

    env = gym.wrappers.RecordVideo(
        gym.make("pih_gym/PegInHole-v0", render_mode="rgb_array", max_episode_s=0.2),
        str(tmp_path / "videos"), episode_trigger=lambda episode: True, disable_logger=True)
    env.reset(seed=0)
    done = False
    while not done:
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        done = terminated or truncated
    env.close()
    videos = list((tmp_path / "videos").glob("*.mp4"))
    assert len(videos) == 1 and videos[0].stat().st_size > 1000


def test_render_without_a_render_mode_warns_with_the_fix():
    from pih_gym.envs.peg_in_hole import PegInHoleEnv

    env = PegInHoleEnv(max_episode_s=0.1)
    env.reset(seed=0)
    with pytest.warns(UserWarning, match='render_mode="rgb_array"'):
        assert env.render() is None
    env.close()


def test_headless_render_without_mujoco_gl_names_the_fix():
    import os
    import subprocess
    import sys
    from pathlib import Path

    code = ("import gymnasium as gym, pih_gym\n"
            "env = gym.make('pih_gym/PegInHole-v0', render_mode='rgb_array')\n"
            "env.reset(seed=0)\n"
            "try:\n"
            "    env.render()\n"
            "except RuntimeError as exc:\n"
            "    print('REFUSED', exc)\n")
    env = {k: v for k, v in os.environ.items()
           if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM", "DISPLAY", "WAYLAND_DISPLAY")}
    env["PYTHONPATH"] = str(Path(__file__).resolve().parents[1])
    result = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                            text=True, timeout=300)
    assert "REFUSED" in result.stdout, result.stderr[-2000:]
    assert "MUJOCO_GL=egl" in result.stdout
