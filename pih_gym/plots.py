"""Figures (matplotlib, headless ``Agg`` backend)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from pih_gym.experiments.induction import InductionRun


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_induction(runs: Sequence[InductionRun], path: str | Path) -> None:
    """Lateral response Δy(t) per matrix (columns: symmetric, asymmetric; rows: μ) and the
    normal force f_z(t), as the paper's Figs. result_sim2_1 / result_sim2_2."""
    plt = _pyplot()
    frictions = sorted({run.mu for run in runs}, reverse=True)
    fig, axes = plt.subplots(len(frictions), 3, figsize=(14, 3.6 * len(frictions)),
                             squeeze=False, sharex=True)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for row, mu in enumerate(frictions):
        ax_sym, ax_asym, ax_fz = axes[row]
        for i, run in enumerate(r for r in runs if r.mu == mu):
            ax = ax_sym if run.matrix.kind == "symmetric" else ax_asym
            colour = colours[i % len(colours)]
            label = run.matrix.name + (" (diverged)" if run.diverged else "")
            ax.plot(run.time_s, run.lateral_mm, color=colour, label=label)
            ax.axhline(run.matrix.design_mm, color=colour, ls=":", lw=0.8)
            ax_fz.plot(run.time_s, run.normal_force_n, color=colour, label=run.matrix.name,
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
