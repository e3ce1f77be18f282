"""Which reading of Table III's "cutoff frequency of derivative filter [Hz]: g = 1.5" to use.

``pih_gym`` applies g as the cutoff of the joint disturbance observer's first-order low-pass
(:attr:`pih_gym.config.JointControlConfig.filter_cutoff_hz`, ``α = 1 − exp(−2π g Ts)``).
Each reading of "1.5" (:data:`READINGS`; above Nyquist only pushes α towards 1) is measured
with otherwise default configs: static accuracy, rotational step and tracking under 15 N in
free space; a flat-plate press, sliding at μ = 0.4 and the paper's induction run in contact.

``python -m pih_gym.experiments.observer_cutoff [--out FILE.md]`` prints a markdown table, one
row per reading; a run whose physics diverges (``ClosedLoop.tick`` False) reads ``diverged``.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from pih_gym import stiffness as st
from pih_gym.config import ControllerConfig, JointControlConfig, SceneConfig
from pih_gym.control.trajectory import PoseCommand, VerticalApproach
from pih_gym.experiments.free_space import (
    Diverged,
    fit_second_order,
    free_space_loop,
    large_triangular_stiffness,
    push_tip,
    tick,
)
from pih_gym.experiments.induction import InductionConfig, induction_matrices, run_induction
from pih_gym.loop import ClosedLoop

#: Readings of the paper's "1.5": label → observer cutoff g [Hz].
READINGS: dict[str, float] = {
    "1.5 rad/s": 1.5 / (2.0 * math.pi),
    "1.5 Hz": 1.5,
    "15 Hz": 15.0,
    "150 Hz": 150.0,
    "1500 rad/s": 1500.0 / (2.0 * math.pi),
    "1.5 kHz": 1500.0,
}
TS_S = ControllerConfig().sampling_time_s
PLATE = SceneConfig(with_hole=False, friction=0.4)
#: Wrench [N, N·m] pushed at the tip for the static-accuracy figure (as tests/test_controller).
STATIC_WRENCH = np.array([2.0, -3.0, 1.5, 0.2, -0.15, 0.1])
PRESS_DEPTH_M = 0.030
"""Command depth below the plate [m]: k_zz = 500 N/m × 30 mm = 15 N."""
SPEED_M_S = 0.010
"""Approach and sliding speed of the command [m/s]."""

Figures = dict[str, float | str]
#: Table columns: figure key → (header, format).
COLUMNS: dict[str, tuple[str, str]] = {
    "g_hz": ("g [Hz]", ".4g"), "alpha": ("α", ".4f"),
    "static_t_pct": ("static err. transl. 10 s [%]", ".2f"),
    "static_r_pct": ("static err. rot. 10 s [%]", ".2f"),
    "omega": ("step ω [rad/s] (7.07)", ".2f"), "zeta": ("step ζ (0.354)", ".3f"),
    "track_um": ("track err. 2 s [µm]", ".1f"), "peak_um": ("peak err. 0.3 s [µm]", ".0f"),
    "press_fz": ("press f_z mean [N]", ".2f"), "press_fz_std": ("press f_z std [N]", ".3f"),
    "press_fz_min": ("press f_z min [N]", ".2f"),
    "press_my_std": ("press m_y std [N·m]", ".4f"),
    "slide_fz_std": ("slide f_z std [N]", ".3f"), "slide_fz_min": ("slide f_z min [N]", ".2f"),
    "n20_mm": ("K_n20 Δy [mm]", ".2f"), "n20_fz": ("K_n20 f_z [N]", ".2f"),
    "n120_mm": ("K_n120 Δy [mm]", ".2f"), "n120_fz": ("K_n120 f_z [N]", ".2f"),
}


def _static(config: ControllerConfig) -> Figures:
    """Relative error [%] of the real tip's static displacement vs ``compliance(K) @ w``."""
    k = large_triangular_stiffness()
    expected = st.compliance(k) @ STATIC_WRENCH
    tip = push_tip(*free_space_loop(k, config), STATIC_WRENCH, 10.0)["tip"]
    error = tip[-200:].mean(axis=0) - expected
    return {f"static_{name}_pct": 100.0 * float(np.linalg.norm(error[b])
                                                / np.linalg.norm(expected[b]))
            for name, b in (("t", slice(0, 3)), ("r", slice(3, 6)))}


def _step(config: ControllerConfig) -> Figures:
    """Fitted ω [rad/s], ζ of the real tip's r_x response to a 0.5 N·m step (diag paper K)."""
    loop, command = free_space_loop(np.diag(st.PAPER_DIAGONAL), config)
    run = push_tip(loop, command, np.array([0, 0, 0, 0.5, 0, 0]), 3.0)
    omega, zeta = fit_second_order(run["time_s"], run["tip"][:, 3], 0.5 / 50.0)
    return {"omega": omega, "zeta": zeta}


def _tracking(config: ControllerConfig) -> Figures:
    """Tracking error [µm] after 2 s of +15 N in z, and its peak in the first 0.3 s."""
    loop, command = free_space_loop(np.diag([5000.0] * 3 + [50.0] * 3), config)
    error = push_tip(loop, command, np.array([0, 0, 15.0, 0, 0, 0]), 2.0)["tracking_error_m"]
    return {"track_um": 1e6 * float(error[-1]),
            "peak_um": 1e6 * float(error[: round(0.3 / TS_S)].max())}


def _plate(config: ControllerConfig) -> Figures:
    """Press a flat plate (15 N design force), then slide in +y at 10 mm/s: contact normal
    force [N] and moment about y [N·m] statistics (``Plant.contact_summary``)."""
    loop = ClosedLoop.alone(PLATE, config, stiffness=np.diag(st.PAPER_DIAGONAL))
    _, rotation = loop.start_pose()
    hx, hy, surface_z = PLATE.nominal_hole_position_m
    loop.reset(qpos=loop.controller.robot.inverse_kinematics(
        np.array([hx, hy, surface_z + 0.010]), rotation, loop.plant.joint_positions()))
    approach = VerticalApproach(loop.start_pose()[0], rotation, surface_z, PRESS_DEPTH_M,
                                SPEED_M_S)

    def record(command: Callable[[float], PoseCommand], seconds: float) -> np.ndarray:
        rows = []
        for _ in range(round(seconds / TS_S)):
            tick(loop, command(loop.time_s))
            rows.append(loop.plant.contact_summary().wrench_on_peg_at_tip[[2, 4]])
        return np.array(rows)

    record(approach, 4.5)
    press = record(approach, 1.0)
    fz, my = press[:, 0], press[:, 1]
    figures: Figures = {"press_fz": float(fz.mean()), "press_fz_std": float(fz.std()),
                        "press_fz_min": float(fz.min()), "press_my_std": float(my.std())}
    t0, p0 = loop.time_s, approach(loop.time_s).position
    twist = np.array([0.0, SPEED_M_S, 0.0, 0.0, 0.0, 0.0])

    def slide(t: float) -> PoseCommand:
        return PoseCommand(p0 + twist[:3] * (t - t0), rotation, twist)

    try:
        fz = record(slide, 1.5)[-round(1.0 / TS_S):, 0]
        figures.update(slide_fz_std=float(fz.std()), slide_fz_min=float(fz.min()))
    except Diverged:
        figures.update(slide_fz_std="diverged", slide_fz_min="diverged")
    return figures


def _induction(config: ControllerConfig) -> Figures:
    """The paper's induction run at μ = 0.4 for K_n20 and K_n120: lateral response [mm] and
    settled controller f_z [N]."""
    matrices = {m.name: m for m in induction_matrices()}
    figures: Figures = {}
    for name, key in (("K_n20", "n20"), ("K_n120", "n120")):
        run = run_induction(matrices[name], 0.4, InductionConfig(controller=config))
        figures[f"{key}_mm"] = "diverged" if run.diverged else run.response_mm
        figures[f"{key}_fz"] = "diverged" if run.diverged else run.settled_fz_n
    return figures


def measure(cutoff_hz: float) -> Figures:
    """All figures (keys of :data:`COLUMNS`) for observer cutoff ``cutoff_hz`` [Hz]."""
    config = ControllerConfig(joint=JointControlConfig(filter_cutoff_hz=cutoff_hz))
    figures: Figures = {"g_hz": cutoff_hz,
                        "alpha": 1.0 - math.exp(-2.0 * math.pi * cutoff_hz * TS_S)}
    keys = list(COLUMNS)
    for experiment, cols in ((_static, keys[2:4]), (_step, keys[4:6]), (_tracking, keys[6:8]),
                             (_plate, keys[8:14]), (_induction, keys[14:18])):
        try:
            figures.update(experiment(config))
        except Diverged:
            figures.update(dict.fromkeys(cols, "diverged"))
    return figures


def markdown_table(results: dict[str, Figures]) -> str:
    """One row per reading, one column per entry of :data:`COLUMNS`."""
    lines = ["| reading | " + " | ".join(h for h, _ in COLUMNS.values()) + " |",
             "|---" * (len(COLUMNS) + 1) + "|"]
    for label, figures in results.items():
        cells = [v if isinstance(v := figures[key], str) else format(v, fmt)
                 for key, (_, fmt) in COLUMNS.items()]
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, help="also write the markdown table to this file")
    args = parser.parse_args(argv)
    start = time.perf_counter()
    results: dict[str, Figures] = {}
    for label, cutoff_hz in READINGS.items():
        results[label] = measure(cutoff_hz)
        print(f"{label}: done at {time.perf_counter() - start:.0f} s", file=sys.stderr,
              flush=True)
    text = (markdown_table(results)
            + f"\n\nRuntime: {time.perf_counter() - start:.0f} s (sequential).\n")
    print(text)
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text)


if __name__ == "__main__":
    main()
