"""Figures (matplotlib, headless ``Agg`` backend). They take plain data (arrays, tuples,
:class:`InductionCurve`), not the objects of the experiments that draw them."""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np


def pyplot():
    """``matplotlib.pyplot`` on the headless ``Agg`` backend (for every figure of the package)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def legend_label(name: str, width: int = 40) -> str:
    """``name`` if it has at most ``width`` characters, else its start and end around "…".

    A sweep's trial names run to ~130 characters; a legend of them squeezes the axes to a
    sliver. The end is kept longer than the start, since that is where ``seed<k>`` is.
    """
    if width < 5:
        raise ValueError(f"legend width must be at least 5 characters, got {width}")
    if len(name) <= width:
        return name
    tail = (width - 1) * 3 // 5
    return f"{name[:width - 1 - tail]}…{name[len(name) - tail:]}"


@dataclass(frozen=True)
class InductionCurve:
    """One run of the induction experiment as :func:`plot_induction` draws it."""

    name: str
    """The stiffness matrix's name (``K_n20``, ``K_d30``, …)."""
    kind: str
    """``"symmetric"`` or ``"asymmetric"``: the column it is drawn in."""
    design_mm: float
    """The designed lateral response Δy [mm] (dotted line)."""
    mu: float
    """Friction coefficient of the plate: the row it is drawn in."""
    time_s: np.ndarray
    lateral_mm: np.ndarray
    """Lateral response Δy(t) of the true tip [mm]."""
    normal_force_n: np.ndarray
    """The controller's tip force f_z(t) [N]."""
    diverged: bool = False


def plot_induction(curves: Sequence[InductionCurve], path: str | Path) -> None:
    """Lateral response Δy(t) per matrix (columns: symmetric, asymmetric; rows: μ) and the
    normal force f_z(t), as the paper's Figs. result_sim2_1 / result_sim2_2."""
    plt = pyplot()
    frictions = sorted({curve.mu for curve in curves}, reverse=True)
    fig, axes = plt.subplots(len(frictions), 3, figsize=(14, 3.6 * len(frictions)),
                             squeeze=False, sharex=True)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for row, mu in enumerate(frictions):
        ax_sym, ax_asym, ax_fz = axes[row]
        for i, curve in enumerate(c for c in curves if c.mu == mu):
            ax = ax_sym if curve.kind == "symmetric" else ax_asym
            colour = colours[i % len(colours)]
            label = curve.name + (" (diverged)" if curve.diverged else "")
            ax.plot(curve.time_s, curve.lateral_mm, color=colour, label=label)
            ax.axhline(curve.design_mm, color=colour, ls=":", lw=0.8)
            ax_fz.plot(curve.time_s, curve.normal_force_n, color=colour, label=curve.name,
                       lw=0.8)
        ax_sym.set_title(f"symmetric K_d, μ = {mu:g}")
        ax_asym.set_title(f"asymmetric (triangular) K_n, μ = {mu:g}")
        ax_fz.set_title(f"normal force at the tip, μ = {mu:g}")
        for ax in (ax_sym, ax_asym):
            ax.set_ylabel("lateral response Δy [mm]")
            ax.legend(loc="upper left", fontsize=8)
            ax.grid(alpha=0.3)
        ax_fz.set_ylabel("f_z [N]")
        ax_fz.set_ylim(-5, 45)
        ax_fz.grid(alpha=0.3)
        ax_fz.legend(loc="upper left", fontsize=7, ncol=2)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    fig.suptitle("Induction on a flat plate: 20 mm peg, command ΔL = 20 mm below the surface "
                 "(dotted: design)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _cell_edges(values: Sequence[float]) -> list[float]:
    """Edges of cells centred on sorted ``values`` (half-way between neighbours)."""
    v = list(values)
    if len(v) == 1:
        return [v[0] - 1.0, v[0] + 1.0]
    mids = [(a + b) / 2 for a, b in itertools.pairwise(v)]
    return [v[0] - (mids[0] - v[0]), *mids, v[-1] + (v[-1] - mids[-1])]


def _success_grid(ax, locations, wins, totals):
    """Success rate per location as coloured cells with ``wins/total`` written in them."""
    xs = sorted({float(x) for x, _ in locations})
    ys = sorted({float(y) for _, y in locations})
    rate = np.full((len(ys), len(xs)), np.nan)
    for (x, y), w, n in zip(locations, wins, totals, strict=True):
        rate[ys.index(float(y)), xs.index(float(x))] = w / n if n else np.nan
    mesh = ax.pcolormesh(_cell_edges(xs), _cell_edges(ys), rate, cmap="RdYlGn", vmin=0.0,
                         vmax=1.0, edgecolors="white", linewidth=0.5)
    small = len(xs) > 5
    for (x, y), w, n in zip(locations, wins, totals, strict=True):
        ax.text(x, y, f"{w}/{n}", ha="center", va="center", fontsize=6 if small else 11,
                color="black")
    ax.set_xticks(xs)
    ax.set_yticks(ys)
    if small:
        ax.tick_params(labelsize=7)
    ax.set_aspect("equal")
    ax.set_xlabel("hole error dx [mm]")
    ax.set_ylabel("hole error dy [mm]")
    return mesh


def plot_success_heatmap(locations: Sequence[tuple[float, float]], wins: Sequence[int],
                         totals: Sequence[int], path: str | Path, title: str = "") -> Path:
    """Success rate per hole position error (the paper's Fig. exp_sr as a heat map), the counts
    ``wins/total`` in the cells. ``locations`` are ``(dx_mm, dy_mm)``."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(4.8, 4.2))
    mesh = _success_grid(ax, locations, wins, totals)
    fig.colorbar(mesh, ax=ax, label="success rate")
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def plot_success_overview(
    panels: Sequence[tuple[str, Sequence[tuple[float, float]], Sequence[int], Sequence[int]]],
    path: str | Path,
    columns: int | None = None,
) -> Path:
    """All success heat maps in one figure: ``panels`` of ``(title, locations, wins, totals)``
    in reading order, ``columns`` per row (default: up to 4)."""
    plt = pyplot()
    columns = columns or min(4, len(panels))
    rows = -(-len(panels) // columns)
    fig, axes = plt.subplots(rows, columns, figsize=(3.3 * columns + 1.0, 3.3 * rows),
                             squeeze=False, sharex=True, sharey=True)
    mesh = None
    for i, (ax, (title, locations, wins, totals)) in enumerate(
            zip(axes.flat, panels, strict=False)):
        mesh = _success_grid(ax, locations, wins, totals)
        ax.set_title(title, fontsize=9)
        if i % columns:
            ax.set_ylabel("")
        if i < len(panels) - columns:
            ax.set_xlabel("")
    for ax in list(axes.flat)[len(panels):]:
        ax.set_visible(False)
    if mesh is not None:
        fig.colorbar(mesh, ax=axes, label="success rate", shrink=0.8)
    fig.savefig(path, dpi=100, bbox_inches="tight")
    plt.close(fig)
    return Path(path)


def plot_episode(trace: dict, path: str | Path, title: str = "",
                 insertion_time_s: float = float("nan")) -> Path:
    """One episode vs time, as the paper's Fig. exp_res: command and tip height, tip forces,
    tip moments, the admittance displacements Δx, Δy and the true lateral error of the tip.

    ``trace``: arrays keyed ``time_s, command_z_mm, tip_z_mm, f_x_n, f_y_n, f_z_n, tau_x_nm,
    tau_y_nm, dx_admittance_mm, dy_admittance_mm, error_x_mm, error_y_mm, lateral_error_mm``
    (see :func:`pih_gym.evaluation.episode.run_episode`). Heights are relative to the nominal plate
    surface; the error is the true tip minus the true hole axis (privileged).
    """
    import math

    plt = pyplot()
    t = trace["time_s"]
    fig, axes = plt.subplots(4, 1, figsize=(8, 9.5), sharex=True)
    ax = axes[0]
    ax.plot(t, trace["command_z_mm"], label="command z", color="k", ls="--")
    ax.plot(t, trace["tip_z_mm"], label="tip z (true)", color="C0")
    ax.set_ylabel("height above\nnominal surface [mm]")
    ax = axes[1]
    for key, label in (("f_x_n", "f_x"), ("f_y_n", "f_y"), ("f_z_n", "f_z")):
        ax.plot(t, trace[key], label=label)
    ax.set_ylabel("tip force [N]")
    ax = axes[2]
    for key, label in (("tau_x_nm", "τ_x"), ("tau_y_nm", "τ_y")):
        ax.plot(t, trace[key], label=label)
    ax.set_ylabel("tip moment [N·m]")
    ax = axes[3]
    ax.plot(t, trace["dx_admittance_mm"], label="Δx (admittance)", color="C0")
    ax.plot(t, trace["dy_admittance_mm"], label="Δy (admittance)", color="C1")
    ax.plot(t, trace["error_x_mm"], label="tip − hole x (true)", color="C0", ls=":")
    ax.plot(t, trace["error_y_mm"], label="tip − hole y (true)", color="C1", ls=":")
    ax.plot(t, trace["lateral_error_mm"], label="lateral error (true)", color="k", lw=0.8)
    ax.set_ylabel("displacement [mm]")
    ax.set_xlabel("time from the start of the approach [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize=7, ncol=2)
        if not math.isnan(insertion_time_s):
            ax.axvline(insertion_time_s, color="g", lw=0.8, ls="-.")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)
