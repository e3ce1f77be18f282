"""Learning curves of training runs: success rate and episode return against agent steps.

Two sources in a run directory (``pih-gym train``'s layout):

* the training episodes, from the ``Monitor`` files ``logs/run_<k>/train_<i>.monitor.csv`` (one
  ``run_<k>`` per invocation, ``--resume`` included; columns ``r, l, t, is_success``). Episodes of
  all envs are ordered by their end time and placed at ``start_timesteps + cumulative length``
  (``start_timesteps`` of the invocation from ``command.json``); shown as a rolling mean;
* the periodic evaluations on the held-out offsets, ``eval/evaluations.npz`` (SB3's
  ``EvalCallback`` format: ``timesteps``, ``results``, ``successes``).

``python -m pih_gym.training.curves RUN_DIR [RUN_DIR ...] --out curves.png`` plots them.
"""

from __future__ import annotations

import argparse
import csv
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np


@dataclass(frozen=True)
class RunCurves:
    """One run's curves. Training: per episode, in order; evaluation: per evaluation round."""

    train_timesteps: np.ndarray
    train_return: np.ndarray
    train_success: np.ndarray
    eval_timesteps: np.ndarray
    eval_return: np.ndarray
    eval_success: np.ndarray
    train_wall_s: np.ndarray
    """Wall time at each training episode's end [s] since the run's first invocation started
    (the Monitor's clock; invocations laid end to end, the gaps between them left out)."""


def _start_timesteps(run_dir: Path) -> list[int]:
    command = run_dir / "command.json"
    if not command.is_file():
        return [0]
    invocations = json.loads(command.read_text()).get("invocations", [])
    return [int(i.get("start_timesteps", 0)) for i in invocations] or [0]


def _read_monitor(path: Path) -> tuple[float, list[tuple[float, float, int, bool]]]:
    """A Monitor file's ``t_start`` (Unix time [s]) and the (end time [s, absolute], return,
    length, success) of each of its episodes."""
    with path.open() as handle:
        first = handle.readline()
        if not first.startswith("#"):
            raise ValueError(f"{path} is not an SB3 Monitor file (no '#{{...}}' header line)")
        t_start = float(json.loads(first[1:])["t_start"])
        rows = []
        for row in csv.DictReader(handle):
            try:
                success = row.get("is_success", "False") == "True"
                rows.append((t_start + float(row["t"]), float(row["r"]), int(row["l"]), success))
            except (KeyError, TypeError, ValueError):  # a line cut short by a kill
                continue
    return t_start, rows


def load_curves(run_dir: str | Path) -> RunCurves:
    """The curves of ``run_dir``; ``FileNotFoundError`` if it has neither monitor logs nor
    evaluations."""
    from pih_gym.training.callbacks import EVALUATIONS_FILE  # imports SB3: not at CLI start-up

    run_dir = Path(run_dir)
    starts = _start_timesteps(run_dir)
    steps, returns, successes, walls = [], [], [], []
    elapsed = 0.0  # wall seconds of the earlier invocations
    for k, start in enumerate(starts, start=1):
        monitors = [_read_monitor(path) for path in
                    sorted((run_dir / "logs" / f"run_{k}").glob("train_*.monitor.csv"))]
        episodes = sorted(row for _, rows in monitors for row in rows)
        if not episodes:
            continue
        t_start = min(start for start, _ in monitors)
        wall = np.array([e[0] for e in episodes]) - t_start + elapsed
        elapsed = float(wall[-1])
        walls.append(wall)
        lengths = np.array([e[2] for e in episodes])
        steps.append(start + np.cumsum(lengths))
        returns.append(np.array([e[1] for e in episodes]))
        successes.append(np.array([e[3] for e in episodes], dtype=float))
    evaluations = run_dir / "eval" / EVALUATIONS_FILE
    if not steps and not evaluations.is_file():
        raise FileNotFoundError(f"{run_dir} has no monitor logs (logs/run_*/train_*.monitor.csv) "
                                f"and no {evaluations.relative_to(run_dir)}")
    if evaluations.is_file():
        data = np.load(evaluations)
        eval_steps = np.asarray(data["timesteps"])
        eval_return = np.asarray(data["results"]).mean(axis=1)
        eval_success = (np.asarray(data["successes"]).mean(axis=1) if "successes" in data
                        else np.full(len(eval_steps), np.nan))
    else:
        eval_steps = eval_return = eval_success = np.zeros(0)

    def joined(parts):
        return np.concatenate(parts) if parts else np.zeros(0)

    return RunCurves(joined(steps), joined(returns), joined(successes), eval_steps, eval_return,
                     eval_success, joined(walls))


def rolling_mean(values: np.ndarray, window: int) -> np.ndarray:
    """Mean of the last ``window`` values at each index (fewer at the start)."""
    if window < 1:
        raise ValueError(f"window must be >= 1, got {window!r}")
    values = np.asarray(values, dtype=float)
    if values.size == 0:
        return values
    sums = np.cumsum(np.concatenate([[0.0], values]))
    index = np.arange(1, values.size + 1)
    low = np.maximum(index - window, 0)
    return (sums[index] - sums[low]) / (index - low)


def plot_curves(runs: Mapping[str, str | Path], path: str | Path, *, window: int = 50,
                baselines: Mapping[str, float] | None = None) -> Path:
    """Success rate and return vs agent steps of each run (label → run dir) in one PNG:
    rolling mean of ``window`` training episodes (line) and the held-out evaluations (dots).
    ``baselines`` (label → success rate) are drawn as horizontal lines on the success panel."""
    from pih_gym.plots import legend_label, pyplot

    plt = pyplot()
    fig, (ax_success, ax_return) = plt.subplots(1, 2, figsize=(11, 5), layout="constrained")
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, (name, run_dir) in enumerate(runs.items()):
        curves = load_curves(run_dir)
        label = legend_label(name)
        color = colors[i % len(colors)]
        if curves.train_timesteps.size:
            ax_success.plot(curves.train_timesteps, rolling_mean(curves.train_success, window),
                            color=color, label=f"{label} (training, last {window} episodes)")
            ax_return.plot(curves.train_timesteps, rolling_mean(curves.train_return, window),
                           color=color, label=f"{label} (training)")
        if curves.eval_timesteps.size:
            ax_success.plot(curves.eval_timesteps, curves.eval_success, "o", color=color,
                            markersize=4, label=f"{label} (held-out evaluation)")
            ax_return.plot(curves.eval_timesteps, curves.eval_return, "o", color=color,
                           markersize=4)
    for j, (label, rate) in enumerate((baselines or {}).items()):
        ax_success.axhline(rate, color="0.3", linestyle=("--", ":", "-.")[j % 3], linewidth=1,
                           label=label)
    ax_success.set(xlabel="agent steps", ylabel="success rate", ylim=(-0.03, 1.03),
                   title="success rate")
    ax_return.set(xlabel="agent steps", ylabel="episode return", title="return")
    for ax in (ax_success, ax_return):
        ax.grid(alpha=0.3)
        ax.xaxis.set_major_formatter(lambda value, _: f"{value / 1000:g}k")
    fig.legend(*ax_success.get_legend_handles_labels(), loc="outside lower center", ncol=3,
               fontsize=7)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def parse_runs(items: Sequence[str]) -> dict[str, str]:
    """``LABEL=DIR`` or ``DIR`` items → label → run directory. An existing directory is taken
    whole (sweep run directories have ``=`` in their names); otherwise the first ``=`` splits."""
    runs = {}
    for item in map(str, items):
        if Path(item).is_dir() or "=" not in item:
            runs[Path(item).name] = item
        else:
            label, _, directory = item.partition("=")
            runs[label] = directory
    return runs


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("runs", nargs="+", metavar="[LABEL=]RUN_DIR",
                        help="training run directories (pih-gym train --out), each optionally "
                             "labelled in the legend as LABEL=RUN_DIR (default label: the "
                             "directory's name)")
    parser.add_argument("--out", type=Path, required=True, help="the PNG to write")
    parser.add_argument("--window", type=int, default=50,
                        help="training episodes in the rolling mean of success rate and return")


def run(args: argparse.Namespace) -> int:
    """Plot from parsed arguments (:func:`add_arguments`)."""
    print(plot_curves(parse_runs(args.runs), args.out, window=args.window))
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    from pih_gym.cli import HelpFormatter

    parser = argparse.ArgumentParser(prog="python -m pih_gym.training.curves",
                                     description="Plot learning curves of training runs.",
                                     formatter_class=HelpFormatter)
    add_arguments(parser)
    return run(parser.parse_args(argv))


if __name__ == "__main__":
    raise SystemExit(main())
