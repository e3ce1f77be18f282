"""One episode to a video: the contact close-up beside its wrench, tilt, lateral error and K.

``pih-gym video --policy analytic --peg 20 --offset-mm -5 -5 --out episode.mp4`` runs one
deterministic episode as the evaluation runs it (the same env, policy loading and reset) with
``render_mode="rgb_array"`` and writes one frame every ``frame_every`` agent steps (default 2:
10 frames per simulated second, played in real time): on the left the scene's close-up
camera, on the right, growing with the episode,

* the tip force ``f_z`` and the lateral force ``|f_xy|`` [N] (measured, tared, at the tip),
* the tip moments ``τ_x``, ``τ_y`` [N·m] — what the cross terms turn into motion,
* the peg's tilt about x and y [mrad] (the observation's rotation vector from the start pose),
* the true lateral error and insertion depth [mm] (privileged, from the plant),

and a line with the time, K's non-zero off-diagonal entries and the outcome. ``.mp4`` needs the
``video`` extra (``pip install 'pih-gym[video]'``: imageio with its ffmpeg), ``.gif`` only
imageio. Frames are streamed to the file, so a 60 s episode needs little memory; rendering and
drawing cost ~0.1–0.5 s per frame on a software OpenGL (a 60 s episode: a few minutes).
Headless machines need ``MUJOCO_GL=egl`` (or ``osmesa``) and its system libraries.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

#: The trace panels right of the camera, top to bottom (each grows with the episode).
_PANELS = ("force", "moment", "tilt", "error")


@dataclass(frozen=True)
class VideoResult:
    """What :func:`record_episode` wrote."""

    path: Path
    frames: int
    success: bool
    insertion_time_s: float | None
    max_force_n: float
    final_lateral_error_mm: float


def _writer(path: Path, fps: float):
    """A streaming imageio writer for ``.mp4`` (ffmpeg) or ``.gif`` (pillow)."""
    try:
        import imageio.v2 as imageio
    except ImportError as exc:  # pragma: no cover - depends on the installed extras
        raise RuntimeError("writing a video needs imageio: pip install 'pih-gym[video]'") from exc
    suffix = path.suffix.lower()
    if suffix == ".mp4":
        try:
            import imageio_ffmpeg  # noqa: F401
        except ImportError as exc:  # pragma: no cover
            raise RuntimeError("an .mp4 needs imageio-ffmpeg: pip install 'pih-gym[video]' "
                               "(or write a .gif)") from exc
        return imageio.get_writer(path, fps=fps, codec="libx264", quality=7,
                                  macro_block_size=8)
    if suffix == ".gif":
        return imageio.get_writer(path, mode="I", duration=1000.0 / fps, loop=0)
    raise ValueError(f"video path must end in .mp4 or .gif, got {str(path)!r}")


class _Figure:
    """The frame layout: camera image left, four growing trace panels right (matplotlib, Agg),
    drawn into an RGB array of a fixed size."""

    def __init__(self, camera: np.ndarray, horizon_s: float, title: str,
                 size: tuple[int, int] = (1280, 560)) -> None:
        import matplotlib

        matplotlib.use("Agg", force=False)
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        self.size = size
        self.figure = Figure(figsize=(size[0] / 100, size[1] / 100), dpi=100)
        self.canvas = FigureCanvasAgg(self.figure)
        grid = self.figure.add_gridspec(4, 2, width_ratios=(1.25, 1.0), left=0.01, right=0.98,
                                        top=0.90, bottom=0.08, hspace=0.35, wspace=0.12)
        self.image_ax = self.figure.add_subplot(grid[:, 0])
        self.image_ax.set_axis_off()
        self.image = self.image_ax.imshow(camera)
        self.title = self.figure.suptitle(title, fontsize=11)
        self.status = self.figure.text(0.01, 0.02, "", fontsize=9, family="monospace")
        labels = {"force": ("force [N]", ("f_z", "|f_xy|")),
                  "moment": ("moment [N·m]", ("τ_x", "τ_y")),
                  "tilt": ("tilt [mrad]", ("about x", "about y")),
                  "error": ("tip [mm]", ("lateral error", "depth"))}
        self.axes: dict[str, Any] = {}
        self.lines: dict[str, list[Any]] = {}
        for row, panel in enumerate(_PANELS):
            ax = self.figure.add_subplot(grid[row, 1])
            ylabel, names = labels[panel]
            ax.set_ylabel(ylabel, fontsize=8)
            ax.tick_params(labelsize=7)
            ax.set_xlim(0.0, horizon_s)
            ax.grid(alpha=0.3)
            self.lines[panel] = [ax.plot([], [], lw=1.0, label=name)[0] for name in names]
            ax.legend(loc="upper right", fontsize=7, ncols=2)
            if row < len(_PANELS) - 1:
                ax.tick_params(labelbottom=False)
            self.axes[panel] = ax
        self.axes[_PANELS[-1]].set_xlabel("time [s]", fontsize=8)

    def draw(self, camera: np.ndarray, time_s: np.ndarray, series: dict[str, np.ndarray],
             status: str) -> np.ndarray:
        self.image.set_data(camera)
        for panel in _PANELS:
            values = series[panel]  # (T, 2)
            for k, line in enumerate(self.lines[panel]):
                line.set_data(time_s, values[:, k])
            low, high = float(np.nanmin(values)), float(np.nanmax(values))
            pad = 0.1 * max(high - low, 1e-9) + 1e-6
            self.axes[panel].set_ylim(low - pad, high + pad)
        self.status.set_text(status)
        self.canvas.draw()
        frame = np.asarray(self.canvas.buffer_rgba())[..., :3].copy()
        if frame.shape[:2] != (self.size[1], self.size[0]):  # Agg rounds inches * dpi
            raise RuntimeError(f"the frame is {frame.shape[1]} x {frame.shape[0]} pixels, "
                               f"asked {self.size[0]} x {self.size[1]}")
        return frame


#: The default frame [pixels]: 1280 × 560, the close-up at 480 × 360 beside the traces.
FRAME_SIZE = (1280, 560)


def check_frame_size(width: int, height: int) -> tuple[int, int]:
    """``(width, height)`` of a video frame; ``ValueError`` naming the bad one unless both are
    integer multiples of 8, width in [320, 4096] and height in [160, 4096]."""
    for name, value, low in (("width", width, 320), ("height", height, 160)):
        if isinstance(value, bool) or not isinstance(value, int | np.integer) \
                or not low <= value <= 4096 or value % 8:
            raise ValueError(f"video {name} must be a multiple of 8 in [{low}, 4096] pixels, "
                             f"got {value!r}")
    return int(width), int(height)


def _camera_size(frame: tuple[int, int]) -> tuple[int, int]:
    """The camera image's size for a frame: 480 × 360 in the default 1280 × 560 frame, in
    proportion otherwise (even, at least 16)."""
    return (max(16, 2 * round(frame[0] * 0.1875)), max(16, 2 * round(frame[1] * 0.3214)))


def _off_diagonal_text(k: np.ndarray) -> str:
    names = ("x", "y", "z", "rx", "ry", "rz")
    entries = [f"k[{names[i]},{names[j]}]={k[i, j]:.4g}" for i in range(6) for j in range(6)
               if i != j and k[i, j] != 0.0]
    return "  ".join(entries) if entries else "K diagonal"


def record_episode(policy: str | Path, peg_mm: int, offset_mm: tuple[float, float],
                   out: str | Path, *, seed: int = 0, env_kwargs: dict[str, Any] | None = None,
                   frame_every: int = 2, fps: float | None = None,
                   width: int = FRAME_SIZE[0], height: int = FRAME_SIZE[1],
                   camera_name: str = "closeup", env_version: int | None = None) -> VideoResult:
    """Run one deterministic episode of ``policy`` (a baseline name or a saved model) on the
    ``peg_mm`` peg with the hole error ``offset_mm`` [mm] and write it to ``out`` (``.mp4`` or
    ``.gif``), one frame every ``frame_every`` agent steps, played at ``fps`` (default: real
    time). ``env_kwargs`` override the env's config (e.g. ``{"max_episode_s": 60}``).

    Every frame is ``width`` × ``height`` pixels (multiples of 8 in [320, 4096] × [160, 4096],
    so the .mp4 encoder keeps them exact; ``ValueError`` naming a bad one); the camera
    ``camera_name`` (``closeup`` or ``free``) fills the left part, rendered at that part's
    size. ``env_version``: as :func:`pih_gym.evaluation.episode.make_env`'s ``version`` (None: a
    saved model's own, a baseline's the default, 1)."""
    from pih_gym.evaluation import make_env, run_episode
    from pih_gym.policies import load_policy

    offset = tuple(float(v) for v in offset_mm)
    if len(offset) != 2 or not all(np.isfinite(offset)):
        raise ValueError(f"offset_mm must be 2 finite values (mm), got {offset_mm!r}")
    if int(frame_every) != frame_every or frame_every < 1:
        raise ValueError(f"frame_every must be an integer >= 1, got {frame_every!r}")
    size = check_frame_size(width, height)
    path = Path(out)
    path.parent.mkdir(parents=True, exist_ok=True)
    camera_size = _camera_size(size)
    env = make_env(policy, peg_mm, env_kwargs, render_mode="rgb_array", width=camera_size[0],
                   height=camera_size[1], camera_name=camera_name, version=env_version)
    try:
        unwrapped = env.unwrapped
        config = unwrapped.config
        fps = fps if fps is not None else 1.0 / (config.agent_period_s * frame_every)
        if not (np.isfinite(fps) and fps > 0):
            raise ValueError(f"fps must be a positive number, got {fps!r}")
        agent = load_policy(policy, env)
        times: list[float] = []
        rows: dict[str, list[tuple[float, float]]] = {panel: [] for panel in _PANELS}
        state: dict[str, Any] = {"frames": 0}

        def on_step(steps: int, obs: np.ndarray, info: dict[str, Any], terminated: bool,
                    truncated: bool) -> None:
            wrench = unwrapped.loop.controller.wrench
            tilt = 1e3 * 0.05 * np.asarray(obs[9:11], dtype=float)  # obs scale 0.05 rad
            times.append(float(info["sim_time_s"]))
            rows["force"].append((wrench[2], float(np.hypot(wrench[0], wrench[1]))))
            rows["moment"].append((wrench[3], wrench[4]))
            rows["tilt"].append((tilt[0], tilt[1]))
            rows["error"].append((1e3 * info["lateral_error_m"],
                                  1e3 * info["insertion_depth_m"]))
            if steps % frame_every and not (terminated or truncated):
                return
            camera = env.render()
            if steps == 0:
                title = (f"{policy} — {peg_mm} mm peg, hole error ({offset[0]:g}, "
                         f"{offset[1]:g}) mm, μ = {info['friction']:g}, seed {seed}")
                state["figure"] = _Figure(camera, config.max_episode_s, title, size)
            outcome = ("approaching" if steps == 0 else "inserted" if info["is_success"]
                       else "failed" if info.get("failure") else
                       "time limit" if truncated else "")
            status = (f"t = {info['sim_time_s']:5.2f} s   {_off_diagonal_text(info['stiffness'])}"
                      f"   peak |f| {info['max_force_n']:.0f} N   {outcome}")
            series = {panel: np.array(values) for panel, values in rows.items()}
            writer.append_data(state["figure"].draw(camera, np.array(times), series, status))
            state["frames"] += 1

        with _writer(path, fps) as writer:
            result, _ = run_episode(env, agent, offset, seed, on_step=on_step)
    finally:
        env.close()
    return VideoResult(path, state["frames"], result["success"],
                       result["insertion_time_s"] if result["success"] else None,
                       result["max_force_n"], result["final_lateral_error_mm"])


# ----------------------------------------------------------------------------- CLI
def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--policy", default="analytic",
                        help="a baseline name (analytic, rcc, symmetric, diagonal-zero) or a "
                             "saved model (.zip or its directory)")
    parser.add_argument("--peg", type=int, default=20, choices=(20, 30), help="peg [mm]")
    parser.add_argument("--offset-mm", type=float, nargs=2, default=(-5.0, -5.0),
                        metavar=("DX", "DY"), help="hole position error [mm]")
    parser.add_argument("--seed", type=int, default=0, help="reset seed")
    parser.add_argument("--env-kwargs", nargs="*", default=None, metavar="NAME=VALUE",
                        help="env config overrides, NAME=VALUE or NAME:VALUE, e.g. "
                             "max_episode_s=60 friction:0")
    parser.add_argument("--frame-every", type=int, default=2,
                        help="one frame every this many agent steps")
    parser.add_argument("--fps", type=float, default=None,
                        help="playback frames per second (None: real time)")
    parser.add_argument("--width", type=int, default=FRAME_SIZE[0],
                        help="frame width [pixels], a multiple of 8")
    parser.add_argument("--height", type=int, default=FRAME_SIZE[1],
                        help="frame height [pixels], a multiple of 8")
    parser.add_argument("--camera", default="closeup", choices=("closeup", "free"),
                        help="the camera: the peg and hole close up, or MuJoCo's free camera "
                             "on the whole scene")
    from pih_gym.envs.registry import DEFAULT_ENV_VERSION, ENV_VERSIONS

    parser.add_argument("--env-version", type=int, choices=ENV_VERSIONS, default=None,
                        help=f"env version (default: a saved model's own, else "
                             f"{DEFAULT_ENV_VERSION}; the videos made before v1 are v0's)")
    parser.add_argument("--out", required=True, help="the video file (.mp4 or .gif)")


def run(args: argparse.Namespace) -> int:
    from pih_gym.cli import parse_env_kwargs

    result = record_episode(args.policy, args.peg, tuple(args.offset_mm), args.out,
                            seed=args.seed, env_kwargs=parse_env_kwargs(args.env_kwargs),
                            frame_every=args.frame_every, fps=args.fps, width=args.width,
                            height=args.height, camera_name=args.camera,
                            env_version=getattr(args, "env_version", None))
    outcome = (f"inserted at {result.insertion_time_s:.2f} s" if result.success
               else "not inserted")
    print(f"{result.path}: {result.frames} frames; {outcome}, peak |f| "
          f"{result.max_force_n:.0f} N, final lateral error {result.final_lateral_error_mm:.2f} mm")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                     formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    add_arguments(parser)
    return run(parser.parse_args(argv))


if __name__ == "__main__":
    raise SystemExit(main())
