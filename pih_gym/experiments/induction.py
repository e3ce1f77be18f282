"""The paper's induction simulation (Sec. III-B, Figs. result_sim2_1 / result_sim2_2).

A 20 mm peg above a flat plate (no hole) is commanded straight down to ``ΔL = 20 mm`` below the
surface. The y–z block of the stiffness couples the normal force into a lateral displacement
``Δy``: the asymmetric ``K_n20 … K_n120`` (printed in the paper, ``[[500, k_yz], [0, 750]]``)
and the symmetric ``K_d20``, ``K_d30`` (not printed; designed here with
:func:`pih_gym.stiffness.symmetric_induction_yz`: same induction at μ = 0 and a settled normal
force of 15 N, positive definite by construction). Each 2×2 block is embedded in the 6-D
``diag(500, ·, ·, 50, 50, 50)``.

Outputs of :func:`reproduce_induction`: ``induction.csv`` with columns
``matrix,kind,design_mm,mu,response_mm,settled_fz_n`` (response: final lateral displacement
of the true tip, mm; settled f_z: the controller's tip force averaged over the last
``settle_window_s``) and ``induction.png`` (time series, as the paper's figures).
"""

from __future__ import annotations

import csv
import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from pih_gym import stiffness
from pih_gym.config import ControllerConfig, SceneConfig
from pih_gym.control.trajectory import VerticalApproach
from pih_gym.loop import ClosedLoop

CSV_COLUMNS = ("matrix", "kind", "design_mm", "mu", "response_mm", "settled_fz_n")


@dataclass(frozen=True)
class InductionConfig:
    """Settings of the induction experiment (paper Sec. III-B defaults)."""

    command_depth_m: float = stiffness.PAPER_COMMAND_DEPTH_M
    """ΔL: how far the command goes below the plate surface [m] (paper: 20 mm)."""
    start_height_m: float = 0.010
    """Tip height above the plate at the start [m]."""
    approach_speed_m_s: float = 0.010
    """Speed of the vertical command [m/s]."""
    duration_s: float = 6.0
    """Simulated time per run [s]."""
    settle_window_s: float = 0.5
    """Final window over which the settled normal force is averaged [s]."""
    frictions: tuple[float, ...] = (0.4, 0.0)
    """Friction coefficients μ to run (paper: 0.4)."""
    asymmetric_designs_mm: tuple[float, ...] = stiffness.PAPER_INDUCTION_DESIGNS_MM
    symmetric_designs_mm: tuple[float, ...] = (20.0, 30.0)
    symmetric_contact_force_n: float = 15.0
    """Settled normal force the symmetric design rule aims at [N]."""
    scene: SceneConfig = field(
        default_factory=lambda: SceneConfig(with_hole=False, plate_half_size_m=0.20)
    )
    controller: ControllerConfig = field(default_factory=ControllerConfig)

    def __post_init__(self) -> None:
        for name in ("command_depth_m", "start_height_m", "approach_speed_m_s", "duration_s",
                     "settle_window_s", "symmetric_contact_force_n"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and np.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a positive finite number, got {value!r}")
        for mu in self.frictions:
            if not (np.isfinite(mu) and mu >= 0):
                raise ValueError(f"frictions must be >= 0, got {mu!r}")
        if self.scene.with_hole:
            raise ValueError("the induction experiment needs a flat plate: scene.with_hole=False")
        if self.settle_window_s >= self.duration_s:
            raise ValueError(
                f"settle_window_s={self.settle_window_s} must be shorter than "
                f"duration_s={self.duration_s}"
            )


@dataclass(frozen=True)
class InductionMatrix:
    name: str
    kind: str  # "asymmetric" or "symmetric"
    design_mm: float
    stiffness: np.ndarray  # (6, 6)


@dataclass
class InductionRun:
    """One run: time series and the settled figures."""

    matrix: InductionMatrix
    mu: float
    time_s: np.ndarray
    lateral_mm: np.ndarray
    """True tip displacement in y from its start [mm]."""
    normal_force_n: np.ndarray
    """The controller's tip force f_z [N]."""
    command_z_mm: np.ndarray
    """Commanded tip height relative to the plate surface [mm]."""
    diverged: bool
    settle_window_s: float

    @property
    def response_mm(self) -> float:
        return float(self.lateral_mm[-1])

    @property
    def settled_fz_n(self) -> float:
        window = self.time_s >= self.time_s[-1] - self.settle_window_s
        return float(np.mean(self.normal_force_n[window]))


def induction_matrices(config: InductionConfig | None = None) -> list[InductionMatrix]:
    """The paper's asymmetric K_n and our symmetric K_d, each embedded in 6-D."""
    config = config or InductionConfig()
    out = []
    for design in config.asymmetric_designs_mm:
        block = stiffness.asymmetric_induction_yz(design / 1000.0, config.command_depth_m)
        out.append(InductionMatrix(f"K_n{design:g}", "asymmetric", design,
                                   stiffness.embed_yz_block(block)))
    for design in config.symmetric_designs_mm:
        block = stiffness.symmetric_induction_yz(
            design / 1000.0, config.command_depth_m,
            contact_force_n=config.symmetric_contact_force_n,
        )
        out.append(InductionMatrix(f"K_d{design:g}", "symmetric", design,
                                   stiffness.embed_yz_block(block)))
    return out


def run_induction(
    matrix: InductionMatrix, mu: float, config: InductionConfig | None = None
) -> InductionRun:
    """Simulate one matrix at one friction coefficient; recorded every 10 ms."""
    config = config or InductionConfig()
    scene = dataclasses.replace(config.scene, friction=mu)
    loop = ClosedLoop.alone(scene, config.controller, stiffness=matrix.stiffness)
    surface_z = scene.nominal_hole_position_m[2]
    _, rotation = loop.start_pose()
    # Start above the plate's centre, offset so that the induced motion stays on the plate.
    hx, hy, _ = scene.nominal_hole_position_m
    start = np.array([hx, hy - 0.5 * scene.plate_half_size_m, surface_z + config.start_height_m])
    robot = loop.controller.robot
    loop.reset(qpos=robot.inverse_kinematics(start, rotation, loop.plant.joint_positions()))
    model_start, _ = loop.start_pose()
    approach = VerticalApproach(
        model_start, rotation, surface_z, config.command_depth_m, config.approach_speed_m_s
    )
    true_start, _ = loop.plant.tip_pose()
    ticks = round(config.duration_s / loop.controller_config.sampling_time_s)
    record_every = 10
    rows = []
    diverged = False
    for k in range(ticks):
        command = approach(loop.time_s)
        if not loop.tick(command):
            diverged = True
            break
        if (k + 1) % record_every == 0:
            tip, _ = loop.plant.tip_pose()
            rows.append((loop.time_s, (tip[1] - true_start[1]) * 1e3,
                         loop.controller.wrench[2], (command.position[2] - surface_z) * 1e3))
    data = np.array(rows) if rows else np.zeros((1, 4))
    return InductionRun(matrix, mu, data[:, 0], data[:, 1], data[:, 2], data[:, 3], diverged,
                        config.settle_window_s)


def reproduce_induction(
    out_dir: str | Path, config: InductionConfig | None = None, progress: bool = False
) -> list[InductionRun]:
    """Run every matrix at every friction, write ``induction.csv`` and ``induction.png``."""
    config = config or InductionConfig()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    runs = []
    jobs = [(m, mu) for mu in config.frictions for m in induction_matrices(config)]
    for i, (matrix, mu) in enumerate(jobs):
        run = run_induction(matrix, mu, config)
        runs.append(run)
        if progress:
            print(f"[{i + 1}/{len(jobs)}] {matrix.name} mu={mu:g}: response "
                  f"{run.response_mm:.2f} mm, f_z {run.settled_fz_n:.2f} N"
                  + (" (DIVERGED)" if run.diverged else ""), flush=True)
    with open(out / "induction.csv", "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(CSV_COLUMNS)
        for run in runs:
            writer.writerow([run.matrix.name, run.matrix.kind, f"{run.matrix.design_mm:g}",
                             f"{run.mu:g}", f"{run.response_mm:.4f}", f"{run.settled_fz_n:.4f}"])
    from pih_gym.plots import InductionCurve, plot_induction

    plot_induction([InductionCurve(r.matrix.name, r.matrix.kind, r.matrix.design_mm, r.mu,
                                   r.time_s, r.lateral_mm, r.normal_force_n, r.diverged)
                    for r in runs], out / "induction.png")
    return runs
