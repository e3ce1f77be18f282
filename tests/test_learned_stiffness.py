"""What a policy's K does over an episode: its summary against the analytic design."""

import numpy as np
import pytest

from pih_gym.evaluation.episode import OFF_DIAGONAL, OFF_DIAGONAL_NAMES
from pih_gym.experiments.learned_stiffness import (
    approach_drift,
    learned_stiffness,
    lift_after_touch,
    stiffness_summary,
)


def _trace(values: np.ndarray) -> dict[str, np.ndarray]:
    """A trace whose K entries are ``values`` (T, 15) after a reset sample far off (the K
    before the first action, which the summary leaves out)."""
    values = np.vstack([np.full((1, 15), 1e6), values])
    return {name: values[:, n] for n, name in enumerate(OFF_DIAGONAL_NAMES)}


def test_the_names_are_the_upper_off_diagonal_entries_with_the_paper_s_two():
    assert len(OFF_DIAGONAL) == 15 and len(set(OFF_DIAGONAL_NAMES)) == 15
    assert OFF_DIAGONAL_NAMES[OFF_DIAGONAL.index((0, 4))] == "k_x_ry"  # k_xβ
    assert OFF_DIAGONAL_NAMES[OFF_DIAGONAL.index((1, 3))] == "k_y_rx"  # k_yα


def test_summary_of_constant_zero_and_switching_k():
    analytic = np.zeros((6, 6))
    analytic[0, 4], analytic[1, 3] = 300.0, -300.0
    scales = np.full((6, 6), 1000.0)
    target = np.array([analytic[i, j] for i, j in OFF_DIAGONAL])
    same = stiffness_summary(_trace(np.tile(target, (50, 1))), analytic, scales)
    assert same["distance_to_analytic"] == pytest.approx(0.0, abs=1e-12)
    assert same["switching"] == pytest.approx(0.0, abs=1e-12)
    assert same["analytic_size"] == pytest.approx(np.sqrt(2 * 0.3 ** 2 / 15))
    zero = stiffness_summary(_trace(np.zeros((50, 15))), analytic, scales)
    assert zero["distance_to_analytic"] == pytest.approx(same["analytic_size"])
    # one entry switching between +-500 (std 500, 0.5 of its range) with mean 0
    switching = np.tile(target, (50, 1))
    switching[:, 7] = np.where(np.arange(50) % 2, 500.0, -500.0)
    summary = stiffness_summary(_trace(switching), analytic, scales)
    assert summary["switching"] == pytest.approx(np.sqrt(0.5 ** 2 / 15))
    assert summary["distance_to_analytic"] == pytest.approx(0.0, abs=1e-12)


def test_the_analytic_design_is_its_own_k_and_diagonal_zero_is_a_full_size_away(tmp_path):
    analytic = learned_stiffness("analytic", 20, "paper", horizon_s=0.5, out_dir=tmp_path)
    assert len(analytic) == 8 and all(r.offset_mm != (0.0, 0.0) for r in analytic)
    # the K of the action, a float32: the analytic K to 1e-8 of the entries' ranges
    assert all(r.distance_to_analytic < 1e-6 and r.switching == 0.0 for r in analytic)
    assert all(r.mean_paper_entries == pytest.approx(r.analytic_paper_entries)
               for r in analytic)
    assert len(list(tmp_path.glob("k_*mm.png"))) == 8
    zero = learned_stiffness("diagonal-zero", 20, "paper", horizon_s=0.5)
    assert all(r.distance_to_analytic == pytest.approx(r.analytic_size) for r in zero)
    assert [r.seed for r in zero] == [r.seed for r in analytic]  # the same episodes


def test_approach_drift_is_the_lateral_motion_before_the_first_contact():
    t = np.arange(6)
    # the command follows the tip here, so only the tip's height says when it touched
    trace = {"tip_z_mm": np.array([5.0, 3.0, 1.0, 0.05, -0.1, -0.2]),
             "error_x_mm": 5.0 + 0.5 * t, "error_y_mm": -2.0 - 0.1 * t}
    trace["command_z_mm"] = trace["tip_z_mm"]
    assert approach_drift(trace) == pytest.approx((1.5, -0.3))  # samples 0 → 3
    assert lift_after_touch(trace) == 0.05  # stayed down after the touch at sample 3
    trace["tip_z_mm"] = np.array([5.0, 0.0, 1.0, 4.0, 0.5, 0.0])  # touched, then hopped 4 mm
    trace["command_z_mm"] = np.array([5.0, 0.5, 0.4, 0.3, 0.2, 0.1])
    assert approach_drift(trace) == pytest.approx((0.5, -0.1))
    assert lift_after_touch(trace) == 4.0
    trace["tip_z_mm"] = np.full(6, 2.0)  # never near the surface: to the end, no lift
    trace["command_z_mm"] = trace["tip_z_mm"]
    assert approach_drift(trace) == pytest.approx((2.5, -0.5))
    assert lift_after_touch(trace) == 0.0
    # hopping from the first landing on, never sampled on the surface: the command reaching
    # the surface (sample 2) is the touch
    trace["tip_z_mm"] = np.array([2.0, 1.0, 0.4, 1.9, 0.9, 3.3])
    trace["command_z_mm"] = np.array([2.0, 1.0, 0.0, -1.0, -2.0, -3.0])
    assert approach_drift(trace) == pytest.approx((1.0, -0.2))
    assert lift_after_touch(trace) == 3.3


def test_the_analytic_design_does_not_drift_before_contact_or_lift_after():
    rows = learned_stiffness("analytic", 20, "paper", horizon_s=2.0)  # contact at ~1.2 s
    assert all(np.hypot(*r.approach_drift_mm) < 0.3 for r in rows)
    assert all(r.lift_mm < 1.5 for r in rows)  # ≤ ~1 mm: the face's centre as it tilts on the rim
