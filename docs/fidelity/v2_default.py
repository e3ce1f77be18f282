"""PegInHole-v2's default reading, checked against the paper's qualitative claims.

Three commands, each writing into ``docs/fidelity/v2_default/``:

    python docs/fidelity/v2_default.py trace     # Fig. exp_res: (−5, −5) mm on the 20 mm peg
    python docs/fidelity/v2_default.py claims    # the time claims, bootstrap 95 % CIs
    python docs/fidelity/v2_default.py grids     # the default's paper grid, v2 beside v1

``trace`` runs one v2 episode (the analytic design, 60 s, the paper grid's first trial at
(−5, −5) mm, ``--seed 0``) with its time series, and checks that it is the same episode as the
readings map's default cell (``readings_map/cells/analytic_20mm_d7.07_L30_mu0.1``, made on v1
with v2's readings as keywords: v2's config is that one, ``tests/test_registry.py``). It marks
the phases the paper describes for Fig. exp_res — contact with the plate, the contact moments,
the drive toward the hole, the drop-in, the insertion — at the first tick each is seen.

``claims`` reads the default cells of both pegs (the map's 20 mm calibration cell at the
fitted ΔL and the held-out 30 mm cell: 9 locations × 5 trials each) and tests the paper's two
time claims on the inserted episodes: "5 mm errors insert faster and with less spread than
5√2 mm errors" on each peg, and "the 20 mm peg is faster on average than the 30 mm peg".
Percentile bootstrap over episodes, resampled within each group, 20,000 draws, seed 36.

``grids`` writes the per-location counts of each baseline on the default's paper grid, v2
(the map's cells) beside v1 (``docs/paper_protocol_v1/mu0.1_60s/results.csv``, the same
seeds), and one heat-map figure.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from readings_map import counts_by_class, counts_by_location, location_class

from pih_gym.evaluation.report import read_results_csv

HERE = Path(__file__).resolve().parent
OUT = HERE / "v2_default"
CELLS = HERE / "readings_map" / "cells"
V1_RESULTS = HERE.parent / "paper_protocol_v1" / "mu0.1_60s" / "results.csv"
#: The map's cell of each peg at v2's defaults (δ_set 5√2 mm, ΔL 30 mm, μ 0.1).
DEFAULT_CELLS = {20: "analytic_20mm_d7.07_L30_mu0.1", 30: "analytic_30mm_d7.07_L30_mu0.1"}
TRACE_LOCATION_MM = (-5.0, -5.0)
BOOTSTRAP_DRAWS = 20_000
BOOTSTRAP_SEED = 36
#: Thresholds of the phase markers: contact once |f_z| exceeds 1 N (20× the sensor noise);
#: the moments once their 1 s RMS exceeds half its largest value before the drop-in.
CONTACT_FORCE_N = 1.0
#: The moments' envelope: their RMS over this window [s] (the rocking's period is ~0.5 s).
MOMENT_WINDOW_S = 1.0


# ----------------------------------------------------------------------------- trace
def run_trace() -> tuple[dict[str, np.ndarray], dict]:
    """The (−5, −5) mm episode of the 20 mm peg on v2 with its time series."""
    from pih_gym.evaluation.episode import make_env, run_episode
    from pih_gym.evaluation.grid import episode_seed, grid_locations
    from pih_gym.policies import load_policy

    index = list(grid_locations("paper")).index(TRACE_LOCATION_MM)
    seed = episode_seed(0, index, 0)
    env = make_env("analytic", 20, {"max_episode_s": 60.0}, version=2)
    last: dict = {}

    def keep_info(steps, obs, info, terminated, truncated) -> None:
        last["info"] = info

    try:
        policy = load_policy("analytic", env)
        fields, trace = run_episode(env, policy, TRACE_LOCATION_MM, seed, record=True,
                                    on_step=keep_info)
        fields["seed"] = seed
        drop_in = last["info"].get("drop_in_time_s")
        fields["drop_in_time_s"] = None if drop_in is None or not math.isfinite(drop_in) \
            else float(drop_in)
    finally:
        env.close()
    return trace, fields


def phases(trace: dict[str, np.ndarray], drop_in_s: float | None) -> dict[str, float | None]:
    """The first time [s] of each phase the paper describes for Fig. exp_res."""
    t = trace["time_s"]
    fz = np.abs(trace["f_z_n"])
    contact = t[np.argmax(fz > CONTACT_FORCE_N)] if (fz > CONTACT_FORCE_N).any() else None
    before = t < (drop_in_s if drop_in_s is not None else np.inf)
    searching = before & (t >= (contact if contact is not None else np.inf))
    moment = np.hypot(trace["tau_x_nm"], trace["tau_y_nm"])
    window = max(1, round(MOMENT_WINDOW_S / float(np.median(np.diff(t)))))
    rms = np.sqrt(np.convolve(moment ** 2, np.ones(window) / window, mode="same"))
    largest = float(rms[searching].max()) if searching.any() else math.nan
    rising = searching & (rms > 0.5 * largest)
    moments = float(t[np.argmax(rising)]) if rising.any() else None
    steady = {"mean_tau_x_nm": float(trace["tau_x_nm"][searching].mean()),
              "mean_tau_y_nm": float(trace["tau_y_nm"][searching].mean()),
              "rms_moment_nm": float(np.sqrt((moment[searching] ** 2).mean()))} \
        if searching.any() else {}
    error = trace["lateral_error_mm"]
    start_error = float(error[0])
    halved = before & (error < 0.5 * start_error)
    drive = float(t[np.argmax(halved)]) if halved.any() else None
    return {"contact_s": None if contact is None else float(contact),
            "moments_half_of_peak_rms_s": moments, "peak_rms_moment_nm": largest,
            **{f"search_{k}": v for k, v in steady.items()},
            "lateral_error_halved_s": drive, "start_lateral_error_mm": start_error,
            "drop_in_s": drop_in_s}


def trace_command(_: argparse.Namespace) -> int:
    from pih_gym.plots import plot_episode

    OUT.mkdir(parents=True, exist_ok=True)
    trace, fields = run_trace()
    marks = phases(trace, fields["drop_in_time_s"])
    stored = [r for r in read_results_csv(CELLS / DEFAULT_CELLS[20] / "results.csv")
              if (r.dx_mm, r.dy_mm) == TRACE_LOCATION_MM and r.trial == 0]
    same = bool(stored) and stored[0].seed == fields["seed"] and \
        stored[0].success == fields["success"] and \
        (not fields["success"] or stored[0].insertion_time_s == fields["insertion_time_s"]) and \
        math.isclose(stored[0].max_force_n, fields["max_force_n"], rel_tol=1e-5)  # CSV: 6 digits
    title = ("PegInHole-v2, analytic (δ_set 5√2 mm, ΔL 30 mm), 20 mm peg at (−5, −5) mm: "
             + (f"inserted at {fields['insertion_time_s']:.1f} s" if fields["success"]
                else "not inserted in 60 s"))
    plot_episode(trace, OUT / "exp_res_20mm.png", title=title,
                 insertion_time_s=fields["insertion_time_s"] if fields["success"] else math.nan)
    record = {"command": "python docs/fidelity/v2_default.py trace", "env_id":
              "pih_gym/PegInHole-v2", "policy": "analytic", "offset_mm": TRACE_LOCATION_MM,
              "seed": fields["seed"], "success": bool(fields["success"]),
              "insertion_time_s": fields["insertion_time_s"],
              "max_force_n": fields["max_force_n"], "phases": marks,
              "same_episode_as_the_map_cell": same}
    (OUT / "exp_res_20mm.json").write_text(json.dumps(record, indent=2) + "\n")
    print(json.dumps(record, indent=2))
    return 0 if same else 1


# ----------------------------------------------------------------------------- claims
def inserted_times(cell: str) -> dict[str, np.ndarray]:
    """Insertion times [s] of the inserted episodes of a cell, by location class."""
    out: dict[str, list[float]] = {"centre": [], "axes": [], "diagonals": []}
    for r in read_results_csv(CELLS / cell / "results.csv"):
        if r.success:
            out[location_class(r)].append(r.insertion_time_s)
    return {k: np.array(v, dtype=float) for k, v in out.items()}


def bootstrap(groups: Sequence[np.ndarray], statistic, draws: int = BOOTSTRAP_DRAWS,
              seed: int = BOOTSTRAP_SEED) -> tuple[float, float, float]:
    """The statistic of ``groups`` and its percentile bootstrap 95 % CI, each group resampled
    with replacement on its own; NaN when a group has fewer than 2 values."""
    if any(len(g) < 2 for g in groups):
        return (math.nan, math.nan, math.nan)
    rng = np.random.default_rng(seed)
    point = float(statistic(*groups))
    values = np.array([statistic(*(g[rng.integers(0, len(g), len(g))] for g in groups))
                       for _ in range(draws)])
    low, high = np.nanquantile(values, [0.025, 0.975])
    return point, float(low), float(high)


def claims(_: argparse.Namespace) -> int:
    OUT.mkdir(parents=True, exist_ok=True)
    times = {peg: inserted_times(cell) for peg, cell in DEFAULT_CELLS.items()}
    rows = []
    for peg in (20, 30):
        axes, diagonals = times[peg]["axes"], times[peg]["diagonals"]
        faster = bootstrap([diagonals, axes], lambda d, a: d.mean() - a.mean())
        spread = bootstrap([diagonals, axes], lambda d, a: d.std(ddof=1) / a.std(ddof=1))
        rows.append({"claim": f"{peg} mm: 5 mm errors insert faster than 5√2 mm",
                     "statistic": "mean time, 5√2 mm − 5 mm [s]", "n": (len(diagonals),
                                                                       len(axes)),
                     "estimate": faster, "holds": faster[1] > 0})
        rows.append({"claim": f"{peg} mm: 5 mm errors spread less than 5√2 mm",
                     "statistic": "SD of time, 5√2 mm / 5 mm", "n": (len(diagonals), len(axes)),
                     "estimate": spread, "holds": spread[1] > 1})
    every = {peg: np.concatenate(list(times[peg].values())) for peg in (20, 30)}
    same_mix = {peg: np.concatenate([times[peg]["axes"], times[peg]["diagonals"]])
                for peg in (20, 30)}
    for label, pool in (("all inserted", every), ("off-centre inserted", same_mix)):
        diff = bootstrap([pool[30], pool[20]], lambda b, a: b.mean() - a.mean())
        rows.append({"claim": f"the 20 mm peg is faster on average ({label})",
                     "statistic": "mean time, 30 mm − 20 mm [s]",
                     "n": (len(pool[30]), len(pool[20])), "estimate": diff,
                     "holds": diff[1] > 0})
    lines = ["| claim | statistic | episodes | estimate (95 % CI) | holds (CI excludes no "
             "effect) |", "|---|---|---|---|---|"]
    for row in rows:
        point, low, high = row["estimate"]
        estimate = "too few insertions" if math.isnan(point) else \
            f"{point:.2f} ({low:.2f} – {high:.2f})"
        holds = "—" if math.isnan(point) else ("yes" if row["holds"] else "no")
        lines.append(f"| {row['claim']} | {row['statistic']} | {row['n'][0]} vs {row['n'][1]} "
                     f"| {estimate} | {holds} |")
    table = "\n".join(lines)
    means = "\n".join(
        f"| {peg} mm | " + " | ".join(
            (f"{times[peg][k].mean():.1f} ± {times[peg][k].std(ddof=1):.1f} s "
             f"({len(times[peg][k])})" if len(times[peg][k]) > 1 else
             f"{len(times[peg][k])} inserted") for k in ("centre", "axes", "diagonals")) + " |"
        for peg in (20, 30))
    text = ("# The paper's time claims on PegInHole-v2's default (generated by "
            "`python docs/fidelity/v2_default.py claims`)\n\n"
            "Insertion times of the inserted episodes (from the start of the approach), "
            "mean ± SD (count):\n\n| peg | centre | 5 mm (axes) | 5√2 mm (diagonals) |\n"
            "|---|---|---|---|\n" + means + "\n\n" + table + "\n\n"
            f"Percentile bootstrap, each group resampled on its own, {BOOTSTRAP_DRAWS:,} draws, "
            f"seed {BOOTSTRAP_SEED}. Times are conditional on insertion.\n")
    (OUT / "claims.md").write_text(text)
    print(text)
    return 0


# ----------------------------------------------------------------------------- grids
def grids(_: argparse.Namespace) -> int:
    from pih_gym.plots import plot_success_overview

    OUT.mkdir(parents=True, exist_ok=True)
    v1 = read_results_csv(V1_RESULTS)
    cells = {("analytic", 20): DEFAULT_CELLS[20], ("analytic", 30): DEFAULT_CELLS[30]}
    for policy in ("rcc", "symmetric", "diagonal-zero"):
        for peg in (20, 30):
            cells[(policy, peg)] = f"{policy}_{peg}mm_d7.07_L30_mu0.1"
    lines = ["| policy | peg | v1 inserted | v2 inserted | v2 centre | v2 axes (5 mm) | "
             "v2 diagonals (5√2 mm) | v1 diagonals |", "|---|---|---|---|---|---|---|---|"]
    panels = []
    for (policy, peg), cell in cells.items():
        path = CELLS / cell / "results.csv"
        old = [r for r in v1 if r.policy == policy and r.peg_mm == peg]
        if not path.exists() or not old:
            continue
        new = read_results_csv(path)
        by_class = counts_by_class(new)
        lines.append(
            f"| {policy} | {peg} mm | {sum(r.success for r in old)}/{len(old)} | "
            f"**{sum(r.success for r in new)}/{len(new)}** | "
            + " | ".join("{}/{}".format(*by_class[c]) for c in ("centre", "axes", "diagonals"))
            + " | {}/{} |".format(*counts_by_class(old)["diagonals"]))
        for version, rows in (("v1", old), ("v2", new)):
            counts = counts_by_location(rows)
            locations = sorted(counts)
            panels.append((f"{policy}, {peg} mm, {version}", locations,
                           [counts[loc][0] for loc in locations],
                           [counts[loc][1] for loc in locations]))
    plot_success_overview(panels, OUT / "grids_v1_v2.png", columns=4)
    text = ("# The default's paper grid, v2 beside v1 (generated by "
            "`python docs/fidelity/v2_default.py grids`)\n\n"
            "9 locations × 5 trials, 60 s, μ 0.1, `--seed 0` (the same episode seeds in both "
            "versions). v2: the readings map's cells at the defaults; v1: "
            "`docs/paper_protocol_v1/mu0.1_60s/results.csv`.\n\n" + "\n".join(lines) +
            "\n\n![v1 and v2 heat maps](grids_v1_v2.png)\n")
    (OUT / "grids.md").write_text(text)
    print(text)
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    for name, function in (("trace", trace_command), ("claims", claims), ("grids", grids)):
        sub.add_parser(name).set_defaults(function=function)
    args = parser.parse_args(argv)
    return args.function(args)


if __name__ == "__main__":
    raise SystemExit(main())
