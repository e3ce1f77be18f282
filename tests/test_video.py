"""``pih-gym video``: one episode to a video file, frame by frame as the episode runs."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest

from pih_gym.video import main, record_episode

imageio = pytest.importorskip("imageio.v3")


@pytest.mark.parametrize("suffix", [".gif", ".mp4"])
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
