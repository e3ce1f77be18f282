"""The readings map of the paper's experiment (``readings.md``): the paper grid over the
pre-registered readings, cell by cell, resumable.

Each cell is one policy on one peg under one set of readings (δ_set, ΔL, μ, approach speed,
the observer's cut-off g, the stiffness in the hole), run on the paper grid (9 locations ×
``trials``, ``--seed 0``, 60 s) with the library's evaluation; its episodes land in
``readings_map/cells/<cell>/results.csv`` with a ``cell.json`` (its readings, env keywords,
wall clock). A cell whose ``results.csv`` holds the trials asked for is skipped, so a part can be
stopped and started again; a 3-trial cell reads the first 3 trials of a 5-trial one (the
episode seeds depend only on location and trial).

    python docs/fidelity/readings_map.py run calibration        # 20 mm, ΔL ∈ {5..30} mm
    python docs/fidelity/readings_map.py fit                    # → readings_map/fit.json
    python docs/fidelity/readings_map.py predict                # → readings_map/prediction.json
    python docs/fidelity/readings_map.py run held_out           # 30 mm at the fitted ΔL
    python docs/fidelity/readings_map.py run baselines one_at_a_time product corners
    python docs/fidelity/readings_map.py report                 # → readings_map/report.md, PNGs
    python docs/fidelity/readings_map.py status                 # cells done / to do, budget

``run`` refuses a 30 mm cell before ``prediction.json`` exists (the held-out peg is not
looked at before its prediction is written, ``readings.md``).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from pih_gym.envs.registry import EXPERIMENT_READINGS
from pih_gym.evaluation.grid import EpisodeResult
from pih_gym.evaluation.report import read_results_csv, write_results_csv

HERE = Path(__file__).resolve().parent
OUT = HERE / "readings_map"
CELLS = OUT / "cells"

DELTA_SETS_MM = (5.0, 5.0 * math.sqrt(2.0))
"""δ_set readings [mm]: the per-axis error, the grid's maximum possible error."""
PRESSES_MM = (5.0, 10.0, 15.0, 20.0, 30.0)
"""ΔL candidates [mm] (``readings.md``)."""
FRICTIONS = (0.0, 0.1, 0.2)
"""μ of the product."""
DEFAULT_DELTA_SET_MM = 5.0 * math.sqrt(2.0)
DEFAULT_FRICTION = 0.1
DEFAULT_APPROACH_MM_S = 5.0
DEFAULT_CUTOFF_HZ = 1.5
DEFAULT_IN_HOLE = "policy"
TIE_BREAK_PRESS_MM = 20.0
"""The text's only ΔL: the fit's tie-break (nearest to it, then the deeper)."""
#: The v1 held-out ratio of the 30 mm peg's insertion rate to the 20 mm peg's under the
#: δ_set = 7 mm design, per location class (``docs/learned/v1/held_out/``, sets 1 and 2):
#: centre 10/10 : 10/10, axes 28/40 : 35/40, diagonals 12/40 : 24/40.
HELD_OUT_RATIOS = {"centre": 1.0, "axes": 28 / 35, "diagonals": 12 / 24}
PREDICTION_DRAWS = 100_000
PREDICTION_SEED = 36


@dataclass(frozen=True)
class Cell:
    """One policy on one peg under one set of readings."""

    policy: str
    peg_mm: int
    delta_set_mm: float = DEFAULT_DELTA_SET_MM
    press_mm: float | None = None
    """ΔL [mm]; None: the fitted one (``fit.json``)."""
    friction: float = DEFAULT_FRICTION
    approach_mm_s: float = DEFAULT_APPROACH_MM_S
    cutoff_hz: float = DEFAULT_CUTOFF_HZ
    in_hole: str = DEFAULT_IN_HOLE
    trials: int = 5

    def resolved(self) -> Cell:
        if self.press_mm is not None:
            return self
        return Cell(**{**asdict(self), "press_mm": fitted_press_mm()})

    @property
    def name(self) -> str:
        cell = self.resolved()
        parts = [cell.policy, f"{cell.peg_mm}mm", f"d{cell.delta_set_mm:.2f}",
                 f"L{cell.press_mm:g}", f"mu{cell.friction:g}"]
        if cell.approach_mm_s != DEFAULT_APPROACH_MM_S:
            parts.append(f"v{cell.approach_mm_s:g}")
        if cell.cutoff_hz != DEFAULT_CUTOFF_HZ:
            parts.append(f"g{cell.cutoff_hz:.3g}")
        if cell.in_hole != DEFAULT_IN_HOLE:
            parts.append(f"hole-{cell.in_hole}")
        return "_".join(parts)

    def env_kwargs(self) -> dict:
        """The cell's env keywords on top of v1: the v2 readings with the cell's values."""
        cell = self.resolved()
        return {**EXPERIMENT_READINGS,
                "command_depth_m": cell.press_mm * 1e-3,
                "design_delta_set_m": cell.delta_set_mm * 1e-3,
                "action.residual_delta_set_m": cell.delta_set_mm * 1e-3,
                "scene.friction": cell.friction,
                "approach_speed_m_s": cell.approach_mm_s * 1e-3,
                "controller.joint.filter_cutoff_hz": cell.cutoff_hz,
                "insertion_stiffness": cell.in_hole}

    @property
    def directory(self) -> Path:
        return CELLS / self.name


def fitted_press_mm() -> float:
    path = OUT / "fit.json"
    if not path.exists():
        raise SystemExit("no fit.json: run the calibration part, then `fit`")
    return float(json.loads(path.read_text())["fitted_press_mm"])


# ----------------------------------------------------------------------------- the parts
def calibration_cells() -> list[Cell]:
    return [Cell("analytic", 20, press_mm=press) for press in PRESSES_MM]


def held_out_cells() -> list[Cell]:
    return [Cell("analytic", 30)]


def baseline_cells() -> list[Cell]:
    return [Cell(policy, peg) for policy in ("rcc", "symmetric", "diagonal-zero")
            for peg in (20, 30)]


def one_at_a_time_cells() -> list[Cell]:
    # The 30 mm peg's other presses first: they test the held-out peg's answer to ΔL (the order
    # changes no episode: every cell has the same seeds).
    cells = [Cell("analytic", 30, press_mm=press) for press in PRESSES_MM]
    for peg in (20, 30):
        cells += [Cell("analytic", peg, delta_set_mm=5.0),
                  *(Cell("analytic", peg, friction=mu) for mu in (0.0, 0.2, 0.4)),
                  Cell("analytic", peg, approach_mm_s=1.0),
                  Cell("analytic", peg, cutoff_hz=1.5 / (2 * math.pi)),
                  Cell("analytic", peg, in_hole="diagonal")]
    return cells


def product_cells() -> list[Cell]:
    return [Cell("analytic", peg, delta_set_mm=d, press_mm=press, friction=mu, trials=3)
            for peg in (20, 30) for d in DELTA_SETS_MM for press in PRESSES_MM
            for mu in FRICTIONS]


def corner_cells() -> list[Cell]:
    cells = []
    for peg in (20, 30):
        for press in (PRESSES_MM[0], PRESSES_MM[-1]):
            for mu in (FRICTIONS[0], FRICTIONS[-1]):
                cells.append(Cell("rcc", peg, press_mm=press, friction=mu, trials=3))
                cells += [Cell("symmetric", peg, delta_set_mm=d, press_mm=press, friction=mu,
                               trials=3) for d in DELTA_SETS_MM]
    return cells


PARTS = {"calibration": calibration_cells, "held_out": held_out_cells,
         "baselines": baseline_cells, "one_at_a_time": one_at_a_time_cells,
         "product": product_cells, "corners": corner_cells}


# ----------------------------------------------------------------------------- running
def stored_trials(cell: Cell) -> int:
    """How many trials per location the cell's directory holds (0: none)."""
    path = cell.directory / "results.csv"
    if not path.exists():
        return 0
    rows = read_results_csv(path)
    return len({r.trial for r in rows}) if len(rows) % 9 == 0 else 0


def cell_results(cell: Cell) -> list[EpisodeResult]:
    """The cell's first ``cell.trials`` trials at each location."""
    rows = read_results_csv(cell.directory / "results.csv")
    return [r for r in rows if r.trial < cell.trials]


def run_cell(cell: Cell, workers: int) -> None:
    from pih_gym.evaluation.running import evaluate

    if stored_trials(cell) >= cell.trials:
        return
    if cell.peg_mm == 30 and not (OUT / "prediction.json").exists():
        raise SystemExit(f"{cell.name}: the 30 mm peg is held out until prediction.json is "
                         "written (`predict`)")
    start = time.time()
    results = evaluate([cell.policy], pegs=[cell.peg_mm], grid="paper", trials=cell.trials,
                       seed=0, env_kwargs=cell.env_kwargs(), workers=workers, progress=True,
                       record_location=None, horizon_s=60.0, env_version=1)
    wall = time.time() - start
    cell.directory.mkdir(parents=True, exist_ok=True)
    write_results_csv(results, cell.directory / "results.csv")
    info = {"cell": asdict(cell.resolved()), "env_version": 1,
            "env_kwargs": cell.env_kwargs(), "grid": "paper", "seed": 0, "horizon_s": 60.0,
            "episodes": len(results), "wall_s": round(wall, 1), "workers": workers}
    (cell.directory / "cell.json").write_text(json.dumps(info, indent=2) + "\n")
    inserted = sum(r.success for r in results)
    print(f"{cell.name}: {inserted}/{len(results)} in {wall / 60:.1f} min", flush=True)


def run_parts(parts: Sequence[str], workers: int) -> None:
    for part in parts:
        for cell in PARTS[part]():
            run_cell(cell, workers)


# ----------------------------------------------------------------------------- statistics
def location_class(r: EpisodeResult) -> str:
    if r.dx_mm == 0 and r.dy_mm == 0:
        return "centre"
    return "diagonals" if r.dx_mm != 0 and r.dy_mm != 0 else "axes"


def counts_by_class(results: Iterable[EpisodeResult]) -> dict[str, tuple[int, int]]:
    out = {"centre": [0, 0], "axes": [0, 0], "diagonals": [0, 0]}
    for r in results:
        k = out[location_class(r)]
        k[0] += int(r.success)
        k[1] += 1
    return {name: (k, n) for name, (k, n) in out.items()}


def counts_by_location(results: Iterable[EpisodeResult]
                       ) -> dict[tuple[float, float], tuple[int, int]]:
    """(inserted, episodes) at each hole error ``(dx_mm, dy_mm)``."""
    out: dict[tuple[float, float], list[int]] = {}
    for r in results:
        k = out.setdefault((r.dx_mm, r.dy_mm), [0, 0])
        k[0] += int(r.success)
        k[1] += 1
    return {loc: (k, n) for loc, (k, n) in out.items()}


def wilson(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """Wilson 95 % interval of k successes in n."""
    if n == 0:
        return (math.nan, math.nan)
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return (max(0.0, centre - half), min(1.0, centre + half))


def fit(_: argparse.Namespace) -> int:
    rows = []
    for cell in calibration_cells():
        if stored_trials(cell) < cell.trials:
            raise SystemExit(f"{cell.name} is not run yet")
        results = cell_results(cell)
        rows.append({"press_mm": cell.press_mm, "inserted": sum(r.success for r in results),
                     "episodes": len(results),
                     "by_class": counts_by_class(results)})
    best = max(r["inserted"] for r in rows)
    tied = [r for r in rows if r["inserted"] == best]
    tied.sort(key=lambda r: (abs(r["press_mm"] - TIE_BREAK_PRESS_MM), -r["press_mm"]))
    chosen = tied[0]
    out = {"rule": "readings.md, 'The calibration rule (ΔL only)'", "candidates": rows,
           "fitted_press_mm": chosen["press_mm"]}
    (OUT / "fit.json").write_text(json.dumps(out, indent=2) + "\n")
    for r in rows:
        print(f"ΔL {r['press_mm']:g} mm: {r['inserted']}/{r['episodes']}  {r['by_class']}")
    print(f"fitted ΔL = {chosen['press_mm']:g} mm")
    return 0


def predicted_counts(by_class: dict[str, tuple[int, int]], episodes: dict[str, int],
                     draws: int = PREDICTION_DRAWS, seed: int = PREDICTION_SEED
                     ) -> tuple[float, tuple[int, int], dict[str, float]]:
    """The held-out prediction (``readings.md``): per class p₃₀ = min(1, ratio × p₂₀), p₂₀ drawn
    from Beta(k + ½, n − k + ½), the 30 mm counts binomial; the mean, the 2.5–97.5 % interval
    of the total, and each class's point p₃₀."""
    rng = np.random.default_rng(seed)
    total = np.zeros(draws)
    point = {}
    for name, (k, n) in by_class.items():
        ratio = HELD_OUT_RATIOS[name]
        point[name] = min(1.0, ratio * k / n)
        p20 = rng.beta(k + 0.5, n - k + 0.5, draws)
        total += rng.binomial(episodes[name], np.minimum(1.0, ratio * p20))
    low, high = np.quantile(total, [0.025, 0.975])
    mean = float(sum(point[name] * episodes[name] for name in point))
    return mean, (int(low), int(high)), point


def predict(_: argparse.Namespace) -> int:
    press = fitted_press_mm()
    cell = Cell("analytic", 20, press_mm=press)
    by_class = counts_by_class(cell_results(cell))
    episodes = {"centre": 5, "axes": 20, "diagonals": 20}
    mean, interval, point = predicted_counts(by_class, episodes)
    out = {"rule": "readings.md, 'The prediction rule for the held-out peg'",
           "fitted_press_mm": press, "calibration_counts_20mm": by_class,
           "ratios": HELD_OUT_RATIOS, "predicted_rate_30mm": point,
           "predicted_inserted_30mm": round(mean, 2), "interval_95": list(interval),
           "of": sum(episodes.values()), "draws": PREDICTION_DRAWS, "seed": PREDICTION_SEED}
    (OUT / "prediction.json").write_text(json.dumps(out, indent=2) + "\n")
    print(f"30 mm at ΔL = {press:g} mm: {mean:.1f} of 45 predicted, 95 % interval "
          f"{interval[0]}–{interval[1]}")
    return 0


# ----------------------------------------------------------------------------- theory
def theory_inserted(cell: Cell) -> tuple[int, int]:
    """The quasi-static theory's inserted count over the cell's episodes (flat face, φ = 1,
    the machined radii) for the analytic or symmetric design of the cell; (count, of)."""
    import gymnasium as gym

    import pih_gym  # noqa: F401  (registers the ids)
    from pih_gym.envs.registry import env_id_for_peg
    from pih_gym.policies import load_policy
    from pih_gym.quasi_static import capture_map, machined_radii, paper_grid_offsets_m

    cell = cell.resolved()
    env = gym.make(env_id_for_peg(cell.peg_mm, 1), **cell.env_kwargs(),
                   **_policy_mode(cell.policy))
    policy = load_policy(cell.policy, env)
    config = env.unwrapped.config
    action, _ = policy.predict(np.zeros(env.observation_space.shape, dtype=np.float32))
    stiffness = config.action.to_stiffness(action)
    scene = config.scene
    r, big_r = machined_radii(scene.peg_radius_m, scene.hole_radius_m, scene.peg_edge_break_m,
                              scene.chamfer_m)
    env.close()
    m = capture_map(paper_grid_offsets_m(), stiffness, cell.friction, cell.press_mm * 1e-3,
                    r, big_r)
    return int(m.inserts.sum()) * cell.trials, 9 * cell.trials


def _policy_mode(policy: str) -> dict:
    from pih_gym.policies import policy_env_kwargs

    return policy_env_kwargs(policy)


# ----------------------------------------------------------------------------- report
def _row(cell: Cell) -> dict | None:
    if stored_trials(cell) < cell.trials:
        return None
    results = cell_results(cell)
    k, n = sum(r.success for r in results), len(results)
    classes = counts_by_class(results)
    times = [r.insertion_time_s for r in results if r.success]
    peaks = [r.max_force_n for r in results if r.success]
    low, high = wilson(k, n)
    theory, of = theory_inserted(cell)
    return {"cell": cell.resolved(), "inserted": k, "episodes": n, "ci": (low, high),
            "axes": classes["axes"], "diagonals": classes["diagonals"],
            "centre": classes["centre"], "theory": (theory, of),
            "median_time_s": float(np.median(times)) if times else math.nan,
            "p95_peak_n": float(np.percentile(peaks, 95)) if peaks else math.nan}


def _table(rows: list[dict], columns: Sequence[str]) -> str:
    head = ["cell", *columns, "inserted (95 % CI)", "centre", "axes", "diagonals",
            "theory φ=1", "median time [s]", "p95 peak of insertions [N]"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for row in rows:
        c = row["cell"]
        values = {"policy": c.policy, "peg": f"{c.peg_mm} mm", "δ_set": f"{c.delta_set_mm:.2f}",
                  "ΔL": f"{c.press_mm:g}", "μ": f"{c.friction:g}",
                  "approach": f"{c.approach_mm_s:g} mm/s", "g": f"{c.cutoff_hz:.3g} Hz",
                  "in hole": c.in_hole}
        low, high = row["ci"]
        lines.append("| " + " | ".join([
            c.name, *(values[col] for col in columns),
            f"{row['inserted']}/{row['episodes']} ({100 * low:.0f}–{100 * high:.0f} %)",
            "{}/{}".format(*row["centre"]), "{}/{}".format(*row["axes"]),
            "{}/{}".format(*row["diagonals"]), "{}/{}".format(*row["theory"]),
            f"{row['median_time_s']:.1f}", f"{row['p95_peak_n']:.0f}"]) + " |")
    return "\n".join(lines)


def _heat_maps(part: str, rows: list[dict]) -> Path:
    """One figure of the part's cells, a success heat map each (``heatmaps_<part>.png``)."""
    from pih_gym.plots import plot_success_overview

    panels = []
    for row in rows:
        cell = row["cell"]
        counts = counts_by_location(cell_results(cell))
        locations = sorted(counts)
        panels.append((cell.name.replace("_", " "), locations,
                       [counts[loc][0] for loc in locations],
                       [counts[loc][1] for loc in locations]))
    return plot_success_overview(panels, OUT / f"heatmaps_{part}.png", columns=5)


def report(_: argparse.Namespace) -> int:
    sections = ["# The readings map: tables (generated by `python docs/fidelity/readings_map.py "
                "report`)", ""]
    columns = ("policy", "peg", "δ_set", "ΔL", "μ", "approach", "g", "in hole")
    done = todo = 0
    for part, cells in PARTS.items():
        try:
            chosen = cells()
        except SystemExit:
            continue
        rows = []
        for cell in chosen:
            try:
                row = _row(cell)
            except SystemExit:
                row = None
            if row is None:
                todo += 1
            else:
                done += 1
                rows.append(row)
        if rows:
            figure = _heat_maps(part, rows)
            sections += [f"## {part} ({len(rows)} of {len(chosen)} cells)", "",
                         _table(rows, columns), "", f"![{part}]({figure.name})", ""]
    sections.append(f"{done} cells done, {todo} to run.")
    (OUT / "report.md").write_text("\n".join(sections) + "\n")
    print(f"wrote {OUT / 'report.md'} ({done} cells, {todo} to run)")
    return 0


def status(_: argparse.Namespace) -> int:
    for part, cells in PARTS.items():
        try:
            chosen = cells()
            done = sum(stored_trials(c) >= c.trials for c in chosen)
            episodes = sum(9 * c.trials for c in chosen if stored_trials(c) < c.trials)
        except SystemExit as exc:
            print(f"{part}: waits ({exc})")
            continue
        print(f"{part}: {done}/{len(chosen)} cells done, {episodes} episodes to run "
              f"(~{episodes * 12 / 3600 / 2:.1f} h on 2 workers)")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run the cells of parts (resumable)")
    run.add_argument("parts", nargs="+", choices=sorted(PARTS))
    run.add_argument("--workers", type=int, default=2)
    for name, function in (("fit", fit), ("predict", predict), ("report", report),
                           ("status", status)):
        sub.add_parser(name).set_defaults(function=function)
    args = parser.parse_args(argv)
    OUT.mkdir(parents=True, exist_ok=True)
    if args.command == "run":
        run_parts(args.parts, args.workers)
        return 0
    return args.function(args)


if __name__ == "__main__":
    sys.exit(main())

