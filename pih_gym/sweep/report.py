"""``pih-gym sweep-report DIR``: one table over seeds, and learning curves with seed bands.

Pure Python (numpy, matplotlib): it reads the trials' files and needs no Ray, so a sweep run on
a cluster can be reported anywhere its directory is.

* Rows: one per group — (algorithm, env, env kwargs, search values), i.e. the trial name without
  ``_seed<seed>`` — over the group's finished seeds; the baselines' evaluation trials (same
  offsets, same episode seeds) are rows too unless excluded.
* Success rate: per seed the fraction of its evaluation episodes that inserted; the row gives
  the mean over seeds ± the half-width of the 95 % confidence interval of that mean (Student t,
  n − 1 degrees of freedom; :func:`pih_gym.sweep.stats.mean_ci`). Insertion time: per seed the
  mean over its successful episodes [s], then mean ± CI over the seeds with at least one
  success (their count is ``insertion_time_n_seeds``). One seed: no interval.
* ``learning_curves.png``: per training group, mean over seeds with a 95 % CI band (thin lines:
  the seeds) of the held-out evaluation during training (``eval/evaluations.npz``: success rate
  and mean return vs. agent steps, each seed interpolated onto the steps of all) and of the
  training episodes (the Monitor logs: success rate and return in 20 bins of agent steps); both
  read by :func:`pih_gym.training.curves.load_curves`.

Writes ``DIR/report/`` (or ``--out``): ``results.csv`` (:data:`CSV_COLUMNS`), ``results.md``,
``learning_curves.png``.
"""

from __future__ import annotations

import csv
import json
import math
import textwrap
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from pih_gym.sweep.runner import SUMMARY_FILE
from pih_gym.sweep.stats import format_mean_ci, mean_ci
from pih_gym.sweep.trial import RESULT_FILE

CSV_COLUMNS = ("algorithm", "env_id", "env_kwargs", "hyperparameters", "group", "n_seeds",
               "seeds", "episodes_per_seed", "success_rate_mean", "success_rate_ci95",
               "insertion_time_s_mean", "insertion_time_s_ci95", "insertion_time_n_seeds",
               "max_force_n_mean")
CURVE_BINS = 20


@dataclass(frozen=True)
class TrialRecord:
    """A finished trial as read from its ``sweep_result.json``."""

    name: str
    group: str
    kind: str
    algorithm: str
    env_id: str
    env_kwargs: dict[str, Any]
    varied: dict[str, Any]
    seed: int
    metrics: dict[str, Any]
    run_dir: Path


@dataclass(frozen=True)
class GroupRow:
    """One row of the report: a group's seeds aggregated."""

    group: str
    kind: str
    algorithm: str
    env_id: str
    env_kwargs: dict[str, Any]
    varied: dict[str, Any]
    seeds: tuple[int, ...]
    episodes_per_seed: tuple[int, ...]
    success_rate: tuple[float, float]
    """Mean over seeds and 95 % CI half-width (NaN with one seed)."""
    insertion_time_s: tuple[float, float]
    insertion_time_n_seeds: int
    max_force_n: float

    def csv_row(self) -> dict[str, str]:
        def number(value: float) -> str:
            return "" if math.isnan(value) else f"{value:.6g}"

        return {
            "algorithm": self.algorithm, "env_id": self.env_id,
            "env_kwargs": json.dumps(self.env_kwargs, sort_keys=True),
            "hyperparameters": json.dumps(self.varied), "group": self.group,
            "n_seeds": str(len(self.seeds)), "seeds": " ".join(map(str, self.seeds)),
            "episodes_per_seed": " ".join(map(str, sorted(set(self.episodes_per_seed)))),
            "success_rate_mean": number(self.success_rate[0]),
            "success_rate_ci95": number(self.success_rate[1]),
            "insertion_time_s_mean": number(self.insertion_time_s[0]),
            "insertion_time_s_ci95": number(self.insertion_time_s[1]),
            "insertion_time_n_seeds": str(self.insertion_time_n_seeds),
            "max_force_n_mean": number(self.max_force_n),
        }


def collect(sweep_dir: str | Path) -> list[TrialRecord]:
    """Every finished trial in ``sweep_dir`` (its direct subdirectories), by name."""
    sweep_dir = Path(sweep_dir)
    if not sweep_dir.is_dir():
        raise FileNotFoundError(f"sweep directory not found: {str(sweep_dir)!r}")
    records = []
    for path in sorted(sweep_dir.glob(f"*/{RESULT_FILE}")):
        try:
            data = json.loads(path.read_text())
            trial = data["trial"]
            records.append(TrialRecord(
                trial["name"], trial["group"], trial["kind"], trial["algorithm"],
                trial["env_id"], dict(trial["env_kwargs"]), dict(trial["varied"]),
                int(trial["seed"]), dict(data["metrics"]), path.parent))
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise ValueError(f"{path} is not a sweep result ({exc})") from None
    return records


def aggregate(records: Sequence[TrialRecord], baselines: bool = True) -> list[GroupRow]:
    """One :class:`GroupRow` per group (training groups first, in name order, then the
    baselines)."""
    groups: dict[str, list[TrialRecord]] = {}
    for record in records:
        if record.kind == "baseline" and not baselines:
            continue
        groups.setdefault(record.group, []).append(record)
    rows = []
    for group, members in groups.items():
        members = sorted(members, key=lambda r: r.seed)
        first = members[0]
        rates = [float(r.metrics["success_rate"]) for r in members]
        times = [float(r.metrics["insertion_time_s"]) for r in members
                 if r.metrics.get("insertion_time_s") is not None]
        forces = [float(r.metrics["max_force_n"]) for r in members]
        rows.append(GroupRow(
            group, first.kind, first.algorithm, first.env_id, first.env_kwargs, first.varied,
            tuple(r.seed for r in members), tuple(int(r.metrics["episodes"]) for r in members),
            mean_ci(rates), mean_ci(times), len(times), float(np.mean(forces))))
    return sorted(rows, key=lambda r: (r.kind != "train", r.group))


def markdown_table(rows: Sequence[GroupRow]) -> str:
    """The report's table (success rate and insertion time: mean ± 95 % CI over seeds)."""
    lines = ["| algorithm | env | env kwargs | hyperparameters | seeds | success rate | "
             "insertion time [s] | peak force [N] |", "|---|---|---|---|---|---|---|---|"]
    for row in rows:
        kwargs = ", ".join(f"{k}={v}" for k, v in row.env_kwargs.items()) or "—"
        varied = ", ".join(f"{k}={v}" for k, v in row.varied.items()) or "—"
        times = format_mean_ci(row.insertion_time_s, 2)
        if row.insertion_time_n_seeds not in (0, len(row.seeds)):
            times += f" ({row.insertion_time_n_seeds} seeds)"
        lines.append(f"| {row.algorithm} | {row.env_id.rsplit('/', 1)[-1]} | {kwargs} | "
                     f"{varied} | {len(row.seeds)} | {format_mean_ci(row.success_rate, 3)} | "
                     f"{times} | {row.max_force_n:.1f} |")
    return "\n".join(lines) + "\n"


def _incomplete(sweep_dir: Path) -> list[dict[str, Any]]:
    try:
        data = json.loads((sweep_dir / SUMMARY_FILE).read_text())
    except (OSError, ValueError):
        return []
    return [t for t in data.get("trials", [])
            if t.get("status") not in ("finished", "finished earlier")]


def write_report(sweep_dir: str | Path, out_dir: str | Path | None = None,
                 baselines: bool = True) -> dict[str, Path]:
    """``results.csv``, ``results.md`` and ``learning_curves.png`` of a sweep directory into
    ``out_dir`` (default ``sweep_dir/report``); returns name → path."""
    sweep_dir = Path(sweep_dir)
    records = collect(sweep_dir)
    if not records:
        raise ValueError(f"{sweep_dir} holds no finished trial ({RESULT_FILE})")
    rows = aggregate(records, baselines)
    out = Path(out_dir) if out_dir is not None else sweep_dir / "report"
    out.mkdir(parents=True, exist_ok=True)
    paths = {"csv": out / "results.csv", "markdown": out / "results.md"}
    with paths["csv"].open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=CSV_COLUMNS)
        writer.writeheader()
        for row in rows:
            writer.writerow(row.csv_row())
    parts = [f"# Sweep report: {sweep_dir.name}\n",
             "Success rate and insertion time: mean over seeds ± half-width of the 95 % "
             "confidence interval (Student t, n − 1 degrees of freedom). A seed's insertion time "
             "is the mean over its successful episodes; seeds without one are left out of that "
             "column (their number in brackets).\n", markdown_table(rows)]
    missing = _incomplete(sweep_dir)
    if missing:
        parts.append(f"Not in the table ({len(missing)} trials not finished):\n")
        parts.append("\n".join(f"- {t['name']}: {t['status']}"
                               + (f" ({t['error']})" if t.get("error") else "")
                               for t in missing) + "\n")
    paths["markdown"].write_text("\n".join(parts))
    curves = plot_learning_curves([r for r in records if r.kind == "train"],
                                  out / "learning_curves.png")
    if curves is not None:
        paths["curves"] = curves
    return paths


# ----------------------------------------------------------------------------- curves
def _binned(steps: np.ndarray, values: np.ndarray, edges: np.ndarray) -> np.ndarray:
    index = np.clip(np.searchsorted(edges, steps, side="right") - 1, 0, len(edges) - 2)
    out = np.full(len(edges) - 1, np.nan)
    for i in range(len(edges) - 1):
        here = values[index == i]
        if len(here):
            out[i] = here.mean()
    return out


def _common_steps(steps: Sequence[np.ndarray]) -> np.ndarray:
    """Every evaluation step of any seed inside the range all seeds cover: the seeds' curves
    are interpolated onto these (a resumed run evaluates at other steps than a fresh one)."""
    low = max(float(s.min()) for s in steps)
    high = min(float(s.max()) for s in steps)
    union = np.unique(np.concatenate([np.asarray(s, dtype=float) for s in steps]))
    inside = union[(union >= low) & (union <= high)]
    return inside if inside.size else np.array([high])


def _band(curves: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Mean and 95 % CI half-width across seeds, per point (NaN-aware)."""
    stack = np.array(curves)  # (seeds, points)
    means, halves = [], []
    for column in stack.T:
        values = [float(v) for v in column if not np.isnan(v)]
        mean, half = mean_ci(values)
        means.append(mean)
        halves.append(0.0 if math.isnan(half) else half)
    return np.array(means), np.array(halves)


def plot_learning_curves(records: Sequence[TrialRecord], path: Path) -> Path | None:
    """The figure described in the module docstring; None when no trial has a curve."""
    groups: dict[str, list[TrialRecord]] = {}
    for record in records:
        groups.setdefault(record.group, []).append(record)
    from pih_gym.training.curves import load_curves

    evaluation: dict[str, list[tuple[np.ndarray, np.ndarray, np.ndarray]]] = {}
    training: dict[str, list[tuple[np.ndarray, np.ndarray, np.ndarray]]] = {}
    for group, members in groups.items():
        for record in members:
            try:
                curves = load_curves(record.run_dir)
            except (FileNotFoundError, ValueError):  # no logs, or not a run directory
                continue
            if curves.eval_timesteps.size:
                evaluation.setdefault(group, []).append(
                    (curves.eval_timesteps, curves.eval_success, curves.eval_return))
            if curves.train_timesteps.size:
                training.setdefault(group, []).append(
                    (curves.train_timesteps, curves.train_success, curves.train_return))
    if not evaluation and not training:
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(12, 8), squeeze=False, layout="constrained")
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, group in enumerate(groups):
        colour = colours[i % len(colours)]
        runs = evaluation.get(group, [])
        if runs:
            x = _common_steps([r[0] for r in runs])
            for column, what in ((0, 1), (1, 2)):
                curves = [np.interp(x, r[0], r[what]) for r in runs]
                _draw(axes[0][column], x, curves, colour, f"{group} ({len(runs)} seeds)")
        runs = training.get(group, [])
        if runs:
            top = max(r[0].max() for r in runs)
            edges = np.linspace(0.0, top, CURVE_BINS + 1)
            centres = 0.5 * (edges[1:] + edges[:-1])
            for column, what in ((0, 1), (1, 2)):
                curves = [_binned(r[0], r[what], edges) for r in runs]
                _draw(axes[1][column], centres, curves, colour, f"{group} ({len(runs)} seeds)")
    titles = (("held-out evaluation: success rate", "held-out evaluation: mean return"),
              ("training episodes: success rate", "training episodes: return"))
    for row in range(2):
        for column in range(2):
            ax = axes[row][column]
            ax.set_title(titles[row][column])
            ax.set_xlabel("agent steps")
            ax.grid(alpha=0.3)
            ax.xaxis.set_major_formatter(lambda value, _: f"{value / 1000:g}k")
            if not ax.lines:
                ax.text(0.5, 0.5, "no data", ha="center", va="center", transform=ax.transAxes)
        axes[row][0].set_ylim(-0.05, 1.05)
    # one legend for the four panels, below them: group names (a trial's varied settings) are
    # long, and a legend inside a panel squeezed its axes
    legend: dict[str, Any] = {}
    for ax in (a for row in axes for a in row):
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            legend.setdefault(textwrap.fill(label, 120), handle)
    if legend:
        fig.legend(list(legend.values()), list(legend), loc="outside lower center", fontsize=7)
    fig.suptitle("Learning curves: mean over seeds, 95 % CI band (Student t), thin: seeds")
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def _draw(ax: Any, x: np.ndarray, curves: list[np.ndarray], colour: str, label: str) -> None:
    mean, half = _band(curves)
    for curve in curves:
        ax.plot(x, curve, color=colour, lw=0.5, alpha=0.35)
    ax.plot(x, mean, color=colour, lw=1.8, label=label)
    ax.fill_between(x, mean - half, mean + half, color=colour, alpha=0.2, lw=0)
