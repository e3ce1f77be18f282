"""Evaluation of policies on a grid of hole position errors (paper Sec. III-C, Figs. exp_sr,
exp_time, exp_res).

Each episode fixes the hole's position error with ``env.reset(seed=…, options={"hole_offset":
(dx, dy)})`` — ``(dx, dy)`` is the true minus the nominal hole position, the paper's error — and
runs the policy until success, failure or the time limit — the evaluation's horizon,
:data:`EVALUATION_HORIZON_S` (60 s, the paper's protocol) unless given, the same for every
policy. The seed of an episode depends only on
``(seed, location index, trial)``, so every policy and peg sees the same seeds, and serial and
parallel runs give identical rows.

One concern per module:

* :mod:`~pih_gym.evaluation.grid` — the grids (:data:`GRIDS`: ``paper`` = {−5, 0, 5}² mm,
  ``dense`` = 11 × 11 over ±8 mm), episode seeds, the episode tasks, :class:`EpisodeResult`.
* :mod:`~pih_gym.evaluation.episode` — the env of a policy and peg (:func:`make_env`), one
  episode and its time series (:func:`run_episode`).
* :mod:`~pih_gym.evaluation.running` — :func:`evaluate`: the tasks in this process, on worker
  processes or on Ray actors (through :mod:`pih_gym.execution`), with progress.
* :mod:`~pih_gym.evaluation.report` — ``results.csv``, ``summary.md``, heat maps and the
  recorded episodes (:func:`write_outputs`).
"""

from __future__ import annotations

from pih_gym.evaluation.episode import check_policies, make_env, run_episode, trained_peg_mm
from pih_gym.evaluation.grid import (
    CSV_COLUMNS,
    EVALUATION_HORIZON_S,
    GRIDS,
    PEG_ENV_IDS,
    EpisodeResult,
    EpisodeTask,
    episode_seed,
    episode_tasks,
    grid_locations,
    policy_label,
)
from pih_gym.evaluation.report import (
    OUTPUT_PATTERNS,
    check_output_dir,
    earlier_outputs,
    prepare_output_dir,
    read_results_csv,
    summary_markdown,
    summary_tables,
    write_outputs,
    write_results_csv,
)
from pih_gym.evaluation.running import (
    BACKENDS,
    DEFAULT_RECORD_LOCATION_MM,
    EpisodeRunner,
    evaluate,
    with_horizon,
)

__all__ = [
    "BACKENDS", "CSV_COLUMNS", "DEFAULT_RECORD_LOCATION_MM", "EVALUATION_HORIZON_S", "GRIDS",
    "OUTPUT_PATTERNS", "PEG_ENV_IDS", "EpisodeResult", "EpisodeRunner", "EpisodeTask",
    "check_output_dir", "check_policies", "earlier_outputs", "episode_seed", "episode_tasks",
    "evaluate", "grid_locations", "make_env", "policy_label", "prepare_output_dir",
    "read_results_csv", "run_episode", "summary_markdown", "summary_tables", "trained_peg_mm",
    "with_horizon", "write_outputs", "write_results_csv",
]
