"""The quasi-static theory's capture maps beside the simulation's, and its paper-grid table.

Run from the repository root::

    python docs/theory/capture_maps.py

Writes ``docs/theory/capture_maps.png`` (analytic design, both pegs × μ ∈ {0.1, 0}: theory,
simulated paper grid, simulated dense grid where one exists) and ``docs/theory/paper_grid.md``
(the theory per paper-grid location for the analytic, RCC, symmetric and diagonal-zero designs,
both pegs, μ ∈ {0, 0.05, 0.1, 0.2}, and the simulation's counts beside where they exist).

The simulation's results are read from the evaluations' ``results.csv`` with the csv module; the
K, μ, horizon and peg of each come from its ``command.json`` (the theory uses the same numbers).
"""

from __future__ import annotations

import csv
import json
import math
import sys
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from pih_gym import stiffness as st  # noqa: E402
from pih_gym.capture_figure import CapturePanel, SimulationGrid, plot_capture_maps  # noqa: E402
from pih_gym.envs.config import PegInHoleConfig  # noqa: E402
from pih_gym.policies import (  # noqa: E402
    DEFAULT_DELTA_SET_M,
    analytic_stiffness,
    diagonal_zero_stiffness,
    rcc_stiffness,
    symmetric_stiffness,
)
from pih_gym.quasi_static import (  # noqa: E402
    capture_map,
    capture_radius_m,
    paper_grid_offsets_m,
    square_grid_offsets_m,
)

OUT = ROOT / "docs" / "theory"
EVALUATIONS = {  # directory -> which files; each holds results.csv and command json(s)
    "docs/evaluation": ("results.csv", ("command.json",)),
    "docs/paper_protocol/mu0_60s": ("results.csv", ("command.json",)),
    "docs/learned/dense_grid": ("results.csv", ("command_dense_a.json", "command_dense_b.json")),
}
DESIGNS = {
    "analytic": analytic_stiffness,
    "rcc": rcc_stiffness,
    "symmetric": symmetric_stiffness,
    "diagonal-zero": diagonal_zero_stiffness,
}
PEGS_MM = (20, 30)
TABLE_FRICTIONS = (0.0, 0.05, 0.1, 0.2)
MAP_HALF_RANGE_M = 0.008
MAP_POINTS = 81  # 0.2 mm spacing over ±8 mm (the simulation's dense grid is 1.6 mm)
MAP_STEP_M = 50e-6  # path step of the maps (the table uses the default 25 µm)


@dataclass(frozen=True)
class Case:
    """The numbers one evaluation ran a (policy, peg) with, from its command.json."""

    policy: str
    peg_mm: int
    friction: float
    horizon_s: float
    peg_radius_m: float
    hole_radius_m: float
    command_depth_m: float
    diagonal: tuple[float, ...]
    grid: str
    trials: int
    source: str


def read_cases() -> dict[tuple[str, str, int], Case]:
    """(source dir, policy, peg_mm) -> Case, from every command.json."""
    cases = {}
    for directory, (_, commands) in EVALUATIONS.items():
        for name in commands:
            command = json.loads((ROOT / directory / name).read_text())
            for key, config in command["configs"].items():
                policy, peg = key.rsplit("@", 1)
                scene = config["scene"]
                r = 0.5 * scene["peg_diameter_m"]
                cases[(directory, policy, int(peg.removesuffix("mm")))] = Case(
                    policy, int(peg.removesuffix("mm")), float(scene["friction"]),
                    float(config["max_episode_s"]), r, r + 0.5 * scene["clearance_m"],
                    float(config["command_depth_m"]), tuple(config["action"]["diagonal"]),
                    command["grid"], int(command["trials"]), directory)
    return cases


def read_successes(directory: str) -> dict[tuple[str, int], dict[tuple[float, float], list]]:
    """(policy, peg_mm) -> {(dx_mm, dy_mm): [successes, trials]} from results.csv."""
    out: dict[tuple[str, int], dict[tuple[float, float], list]] = defaultdict(
        lambda: defaultdict(lambda: [0, 0]))
    with (ROOT / directory / EVALUATIONS[directory][0]).open(newline="") as f:
        for row in csv.DictReader(f):
            cell = out[(row["policy"], int(row["peg_mm"]))][(float(row["dx_mm"]),
                                                             float(row["dy_mm"]))]
            cell[0] += int(row["success"])
            cell[1] += 1
    return out


def config_for(case: Case) -> PegInHoleConfig:
    """The env config of a case, checked against its command.json's numbers."""
    config = PegInHoleConfig.from_kwargs(peg_diameter_m=2 * case.peg_radius_m,
                                         clearance_m=2 * (case.hole_radius_m - case.peg_radius_m),
                                         friction=case.friction,
                                         command_depth_m=case.command_depth_m)
    assert tuple(config.action.diagonal) == case.diagonal, (config.action.diagonal, case)
    return config


def theory_map(K: np.ndarray, mu: float, case: Case):
    offsets = square_grid_offsets_m(MAP_HALF_RANGE_M, MAP_POINTS)
    grid = capture_map(offsets, K, mu, case.command_depth_m, case.peg_radius_m,
                       case.hole_radius_m, step_m=MAP_STEP_M)
    axis_mm = np.linspace(-MAP_HALF_RANGE_M, MAP_HALF_RANGE_M, MAP_POINTS) * 1e3
    shape = (MAP_POINTS, MAP_POINTS)  # dy outer, dx inner
    return axis_mm, grid.inserts.reshape(shape), grid.final_distance_m.reshape(shape) * 1e3


def simulation_grid(case: Case, counts: dict) -> SimulationGrid:
    locations = sorted(counts)
    return SimulationGrid(
        f"{case.grid} grid, {case.trials} trial{'s' if case.trials > 1 else ''}, "
        f"{case.horizon_s:g} s",
        np.array([x for x, _ in locations]), np.array([y for _, y in locations]),
        np.array([counts[p][0] for p in locations]), np.array([counts[p][1] for p in locations]))


def agreement_row(name: str, sim: SimulationGrid, K: np.ndarray, mu: float, case: Case
                  ) -> str:
    """Theory vs simulation at the simulated locations: a location counts as inserting in the
    simulation when at least half its trials did."""
    offsets = np.column_stack([sim.dx_mm, sim.dy_mm]) * 1e-3
    theory = capture_map(offsets, K, mu, case.command_depth_m, case.peg_radius_m,
                         case.hole_radius_m).inserts
    simulated = 2 * np.asarray(sim.successes) >= np.asarray(sim.trials)
    both = int(np.sum(theory & simulated))
    only_theory = int(np.sum(theory & ~simulated))
    only_sim = int(np.sum(~theory & simulated))
    agree = int(np.sum(theory == simulated))
    return (f"| {name} | {sim.label} | {int(theory.sum())}/{len(theory)} | "
            f"{int(simulated.sum())}/{len(theory)} | {agree}/{len(theory)} | {both} | "
            f"{only_theory} | {only_sim} |")


def figure(cases: dict, successes: dict) -> tuple[list[str], list[str]]:
    panels = []
    notes = []
    agreement: list[str] = []
    for mu, paper_dir in ((0.1, "docs/evaluation"), (0.0, "docs/paper_protocol/mu0_60s")):
        for peg in PEGS_MM:
            case = cases[(paper_dir, "analytic", peg)]
            assert case.friction == mu, case
            K = analytic_stiffness(config_for(case))
            np.testing.assert_allclose(K, st.analytic_design_for_peg(
                DEFAULT_DELTA_SET_M, case.peg_radius_m, case.hole_radius_m,
                case.command_depth_m, np.array(case.diagonal)))
            axis_mm, inserts, final_mm = theory_map(K, mu, case)
            sims = [simulation_grid(case, successes[paper_dir][("analytic", peg)])]
            dense = cases.get(("docs/learned/dense_grid", "analytic", peg))
            if dense is not None and dense.friction == mu:
                # Same design; the horizon may differ (each grid's label states its own).
                assert (dense.command_depth_m, dense.diagonal) == (
                    case.command_depth_m, case.diagonal), dense
                sims.append(simulation_grid(dense, successes["docs/learned/dense_grid"][
                    ("analytic", peg)]))
            else:
                notes.append(f"analytic, {peg} mm, μ = {mu:g}: no simulated dense grid in docs/")
            for sim in sims:
                agreement.append(agreement_row(f"analytic, {peg} mm, μ = {mu:g}", sim, K, mu,
                                               case))
            panels.append(CapturePanel(f"analytic, {peg} mm peg, μ = {mu:g}", axis_mm, axis_mm,
                                       inserts, final_mm, tuple(sims)))
    plot_capture_maps(panels, OUT / "capture_maps.png")
    return notes, agreement


def cell_text(outcome: str, start_m: np.ndarray, final_m: np.ndarray, surplus_m: float) -> str:
    if outcome == "inserts":
        return "in" if math.isinf(surplus_m) else f"in +{surplus_m * 1e3:.2f}"
    if outcome != "stalls":
        return outcome
    d = float(np.hypot(*final_m))
    on_ray = abs(start_m[0] * final_m[1] - start_m[1] * final_m[0]) <= 1e-9 * max(
        1e-9, float(np.hypot(*start_m))) * max(d, 1e-9) and d <= float(np.hypot(*start_m))
    if on_ray:
        return f"{d * 1e3:.2f}" if d < np.hypot(*start_m) - 1e-9 else f"{d * 1e3:.2f}·"
    return f"({final_m[0] * 1e3:.2f}, {final_m[1] * 1e3:.2f})"


def table(cases: dict, successes: dict) -> str:
    offsets = paper_grid_offsets_m()
    heads = [f"({dx * 1e3:+.0f}, {dy * 1e3:+.0f})" for dx, dy in offsets]
    lines = [
        "# The quasi-static theory on the paper grid",
        "",
        "Generated by `python docs/theory/capture_maps.py` "
        "(model: `pih_gym/quasi_static.py`). Columns: hole error (dx, dy) in mm. A cell is "
        "`in +s` (the theory inserts; s = smallest surplus of drive over remaining distance "
        "along the path, mm), `in` (starts over the hole), or the distance from the hole where "
        "the peg comes to rest, mm (every stall here lies on the start's ray toward the hole; "
        "`·` = never moves: the drive does not exceed μ f_z / k at the start). "
        "`theory` = locations that insert; `sim` = the simulation's inserted/episodes at the same "
        "K and μ where an evaluation in `docs/` ran it (60 s horizon, 5 trials).",
        "",
        "Every design: the config's diagonal [500 500 500 50 50 50] (RCC: rotational 200), "
        "ΔL = 20 mm, δ_set = 5 mm; f_z = 10 N in all of them. 20 mm peg: 40 µm diametral "
        "clearance; 30 mm: 420 µm.",
        "",
        "| design | peg | μ | " + " | ".join(heads) + " | theory | sim |",
        "|---" * (len(heads) + 5) + "|",
    ]
    for design, make in DESIGNS.items():
        for peg in PEGS_MM:
            base = cases[("docs/evaluation", "analytic", peg)]
            for mu in TABLE_FRICTIONS:
                case = Case(design, peg, mu, base.horizon_s, base.peg_radius_m,
                            base.hole_radius_m, base.command_depth_m, base.diagonal, "paper", 0,
                            "theory")
                K = make(config_for(case))
                grid = capture_map(offsets, K, mu, case.command_depth_m, case.peg_radius_m,
                                   case.hole_radius_m)
                cells = [cell_text(o, s, f, u) for o, s, f, u in zip(
                    grid.outcome, grid.start_offset_m, grid.final_offset_m, grid.surplus_m,
                    strict=True)]
                sim = "—"
                for directory in ("docs/evaluation", "docs/paper_protocol/mu0_60s"):
                    sim_case = cases.get((directory, design, peg))
                    if sim_case is not None and sim_case.friction == mu:
                        counts = successes[directory][(design, peg)]
                        sim = (f"{sum(c[0] for c in counts.values())}/"
                               f"{sum(c[1] for c in counts.values())}")
                lines.append(f"| {design} | {peg} mm | {mu:g} | " + " | ".join(cells)
                             + f" | {int(grid.inserts.sum())}/9 | {sim} |")
    return "\n".join(lines) + "\n"


def radius_table(cases: dict) -> list[str]:
    """Capture radius along +x and along the diagonal (the designs here are the same in every
    direction; both are printed to show it)."""
    lines = ["", "## Capture radius (theory)", "",
             "Largest start distance that still inserts, mm, along +x / along (1, 1) "
             "(`quasi_static.capture_radius_m`). For the analytic design "
             "ρ(μ) = min_δ(|c| f_z l(δ) + δ) − μ f_z / k_yy: 2 mm less per 0.1 of μ.", "",
             "| design | peg | " + " | ".join(f"μ = {mu:g}" for mu in TABLE_FRICTIONS) + " |",
             "|---|---|" + "---|" * len(TABLE_FRICTIONS)]
    for design in ("analytic", "symmetric"):
        for peg in PEGS_MM:
            base = cases[("docs/evaluation", "analytic", peg)]
            cells = []
            for mu in TABLE_FRICTIONS:
                case = Case(design, peg, mu, base.horizon_s, base.peg_radius_m,
                            base.hole_radius_m, base.command_depth_m, base.diagonal, "paper", 0,
                            "theory")
                K = DESIGNS[design](config_for(case))
                radii = [capture_radius_m(d, K, mu, case.command_depth_m, case.peg_radius_m,
                                          case.hole_radius_m, tolerance_m=1e-6)
                         for d in ((1.0, 0.0), (1.0, 1.0))]
                cells.append(" / ".join(f"{x * 1e3:.2f}" for x in radii))
            lines.append(f"| {design} | {peg} mm | " + " | ".join(cells) + " |")
    return lines


def main() -> None:
    cases = read_cases()
    successes = {d: read_successes(d) for d in EVALUATIONS}
    OUT.mkdir(parents=True, exist_ok=True)
    notes, agreement = figure(cases, successes)
    lines = [
        "", "## Theory vs simulation, location by location (analytic design)", "",
        "`capture_maps.png` draws these. A location inserts in the simulation when at least half "
        "its trials did. Simulation horizon 60 s (the paper grids, 5 trials: `docs/evaluation/`, "
        "`docs/paper_protocol/mu0_60s/`) and 15 s (the learned models' dense grid, 1 trial).",
        "",
        "| case | simulation | theory inserts | sim inserts | agree | both | theory only | "
        "sim only |", "|---|---|---|---|---|---|---|---|", *agreement, "",
        *(f"- {n}" for n in notes)]
    lines += radius_table(cases)
    (OUT / "paper_grid.md").write_text(table(cases, successes) + "\n".join(lines) + "\n")
    for note in notes:
        print(note)
    print(f"wrote {OUT / 'paper_grid.md'} and {OUT / 'capture_maps.png'}")


if __name__ == "__main__":
    main()
