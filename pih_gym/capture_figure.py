"""Capture-region figure: the quasi-static theory's map beside the simulation's, from plain arrays.

matplotlib (headless ``Agg`` backend) is imported on the first call, not at import. Nothing here
computes a prediction or runs an episode: the caller passes the theory's grid
(:func:`pih_gym.quasi_static.capture_map` reshaped) and the simulation's per-location success
counts (read from an evaluation's ``results.csv``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["CapturePanel", "SimulationGrid", "plot_capture_maps"]


@dataclass(frozen=True)
class SimulationGrid:
    """The simulation's successes per start location, e.g. one evaluation's ``results.csv``.

    Offsets are the hole's position error (dx, dy) = hole relative to the tip at the start [mm].
    """

    label: str
    """What it is (source, grid, trials, horizon), for the panel's title."""
    dx_mm: np.ndarray
    """(m,) start offsets, dx [mm]."""
    dy_mm: np.ndarray
    """(m,) start offsets, dy [mm]."""
    successes: np.ndarray
    """(m,) int, inserted episodes per location."""
    trials: np.ndarray
    """(m,) int, episodes per location (≥ 1)."""

    def __post_init__(self) -> None:
        m = len(self.dx_mm)
        for name in ("dy_mm", "successes", "trials"):
            if len(getattr(self, name)) != m:
                raise ValueError(f"{name} must have length {m}, got {len(getattr(self, name))}")
        if m and not np.all(np.asarray(self.trials) >= 1):
            raise ValueError(f"trials must be >= 1, got {np.asarray(self.trials)}")


@dataclass(frozen=True)
class CapturePanel:
    """One row of the figure: a (K, μ, peg) case, the theory's map first, then each simulation.

    Offsets are the hole's position error (dx, dy) = hole relative to the tip at the start [mm].
    """

    title: str
    """Row title, e.g. ``"analytic, 20 mm peg, μ = 0.1"``."""
    theory_dx_mm: np.ndarray
    """(nx,) the theory grid's dx values, ascending [mm]."""
    theory_dy_mm: np.ndarray
    """(ny,) the theory grid's dy values, ascending [mm]."""
    theory_inserts: np.ndarray
    """(ny, nx) bool: the theory predicts insertion from this start."""
    theory_final_distance_mm: np.ndarray
    """(ny, nx) where the theory's peg comes to rest, distance from the hole [mm]."""
    simulations: tuple[SimulationGrid, ...]
    """The simulation's grids for the same K and μ (may be empty)."""

    def __post_init__(self) -> None:
        ny, nx = len(self.theory_dy_mm), len(self.theory_dx_mm)
        for name in ("theory_inserts", "theory_final_distance_mm"):
            shape = np.shape(getattr(self, name))
            if shape != (ny, nx):
                raise ValueError(f"{name} must have shape ({ny}, {nx}), got {shape}")


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _edges(centres: np.ndarray) -> np.ndarray:
    c = np.asarray(centres, dtype=float)
    if c.size == 1:
        return np.array([c[0] - 0.5, c[0] + 0.5])
    mid = 0.5 * (c[1:] + c[:-1])
    return np.concatenate([[2 * c[0] - mid[0]], mid, [2 * c[-1] - mid[-1]]])


def _sim_cell_mm(dx: np.ndarray, dy: np.ndarray) -> float:
    values = np.unique(np.concatenate([dx, dy]))
    steps = np.diff(values)
    return float(steps.min()) if steps.size else 1.0


def plot_capture_maps(panels: Sequence[CapturePanel], path: str | Path,
                      limit_mm: float = 8.5, stall_scale_mm: float = 8.0) -> None:
    """One row per panel: the theory's map (green = inserts; grey = where the peg stalls, darker
    = farther from the hole), then each simulation grid's success fraction per location
    (red → green, ``k/n`` written where there are few locations); the theory's capture boundary
    (black line) is drawn on every map. A panel with fewer simulations leaves its last columns
    empty. Writes a PNG (or any matplotlib format by suffix) to ``path``."""
    if not panels:
        raise ValueError("plot_capture_maps needs at least one panel")
    plt = _pyplot()
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch, Rectangle

    columns = 1 + max(len(p.simulations) for p in panels)
    fig, axes = plt.subplots(len(panels), columns, figsize=(4.6 * columns + 1.2,
                                                            4.7 * len(panels)), squeeze=False)
    green = ListedColormap(["#4caf50"])
    success_cmap = plt.get_cmap("RdYlGn")
    stall_mesh = None
    for row, panel in enumerate(panels):
        ax_t = axes[row][0]
        xe, ye = _edges(panel.theory_dx_mm), _edges(panel.theory_dy_mm)
        inserts = np.asarray(panel.theory_inserts, dtype=bool)
        final = np.ma.masked_where(inserts, np.asarray(panel.theory_final_distance_mm))
        stall_mesh = ax_t.pcolormesh(xe, ye, final, cmap="Greys", vmin=0.0, vmax=stall_scale_mm,
                                     shading="flat")
        ax_t.pcolormesh(xe, ye, np.ma.masked_where(~inserts, inserts.astype(float)), cmap=green,
                        shading="flat")
        ax_t.set_title(f"{panel.title}\ntheory (quasi-static): inserts from "
                       f"{int(inserts.sum())}/{inserts.size} starts", fontsize=10)
        for col in range(columns):
            ax = axes[row][col]
            if col > len(panel.simulations):
                ax.axis("off")
                continue
            if inserts.any() and not inserts.all():
                ax.contour(panel.theory_dx_mm, panel.theory_dy_mm, inserts.astype(float),
                           levels=[0.5], colors="k", linewidths=1.6)
            ax.plot([0.0], [0.0], marker="+", color="k", ms=10)
            for v in (-5.0, 5.0):  # the paper's ±5 mm
                ax.axhline(v, color="0.5", lw=0.5, ls=":")
                ax.axvline(v, color="0.5", lw=0.5, ls=":")
            ax.set_xlim(-limit_mm, limit_mm)
            ax.set_ylim(-limit_mm, limit_mm)
            ax.set_aspect("equal")
            ax.set_xlabel("hole error dx [mm]")
            ax.set_ylabel("hole error dy [mm]")
        for col, sim in enumerate(panel.simulations, start=1):
            ax = axes[row][col]
            dx = np.asarray(sim.dx_mm, dtype=float)
            dy = np.asarray(sim.dy_mm, dtype=float)
            k = np.asarray(sim.successes, dtype=int)
            n = np.asarray(sim.trials, dtype=int)
            side = 0.9 * min(_sim_cell_mm(dx, dy), 3.0)
            for x, y, ki, ni in zip(dx, dy, k, n, strict=True):
                ax.add_patch(Rectangle((x - side / 2, y - side / 2), side, side,
                                       fc=success_cmap(ki / ni), ec="0.3", lw=0.4))
                if len(dx) <= 25:
                    ax.text(x, y, f"{ki}/{ni}", ha="center", va="center", fontsize=11,
                            fontweight="bold", zorder=5,
                            bbox={"boxstyle": "round,pad=0.15", "fc": "white", "alpha": 0.75,
                                  "lw": 0})
            ax.set_title(f"{panel.title}\nsimulation: {sim.label}; inserted "
                         f"{int(k.sum())}/{int(n.sum())}", fontsize=10)
    fig.legend(handles=[Patch(color="#4caf50", label="theory: inserts"),
                        Patch(color="0.55", label="theory: stalls (shade = final distance)"),
                        plt.Line2D([], [], color="k", lw=1.6, label="theory's capture boundary"),
                        plt.Line2D([], [], color="0.5", lw=0.5, ls=":", label="±5 mm")],
               loc="lower center", ncol=4, fontsize=10, frameon=False)
    fig.tight_layout(rect=(0.0, 0.025, 0.92, 1.0))
    cax = fig.add_axes((0.93, 0.55, 0.012, 0.35))
    fig.colorbar(stall_mesh, cax=cax, label="theory: stall distance from hole [mm]")
    sax = fig.add_axes((0.93, 0.1, 0.012, 0.35))
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize

    fig.colorbar(ScalarMappable(Normalize(0.0, 1.0), success_cmap), cax=sax,
                 label="simulation: success fraction")
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)
