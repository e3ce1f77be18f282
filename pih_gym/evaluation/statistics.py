"""Peak statistics of evaluated episodes and paired hierarchical bootstrap CIs of their ratios.

Why beside the all-episode p95 peak: every insertion ends in a drop into the hole, and a failure
slides on the plate at low force, so the p95 over all episodes charges a policy for each
insertion it adds. Here:

* **per-insertion peaks**: the episode peak of the inserted episodes only
  (:func:`inserted_peaks`), and the drop-in peak of those episodes — the largest step peak in
  the :data:`~pih_gym.evaluation.grid.DROP_WINDOW_S` before the insertion
  (:attr:`~pih_gym.evaluation.grid.EpisodeResult.drop_peak_n`, :func:`drop_peaks`);
* **CVaR₀.₉** beside the p95 (:func:`cvar`): the mean of the worst 10 % of the peaks, so one
  episode more or less at the tail moves it by its share, not by a jump to the next order
  statistic;
* **a paired hierarchical bootstrap** of a ratio policy / reference
  (:func:`hierarchical_bootstrap_ratio`): each replicate draws the policy's training seeds with
  replacement and, once for all of them and the reference, the episodes with replacement (the
  same episodes: paired), then takes the statistic of the policy's values pooled over the drawn
  seeds and episodes over that of the reference's values on the drawn episodes. The reference is
  resampled too, so its own sampling error is in the CI. A group of one seed has no seed
  variance to resample: its goal is *not decidable* (:attr:`RatioEstimate.decidable`).

The p95 is ``np.percentile``'s (linear), as in the tables; of a pool that holds a seed twice it
differs slightly from that seed's own, while the mean and the CVaR depend on the distribution
only.

Arrays: ``values[s, e]`` of seed ``s`` on episode ``e`` (the same episode order for every seed and
the reference), NaN where an episode does not count (not inserted, for a per-insertion
statistic). The reference is ``(E,)`` (one set of values, drawn once per replicate) or ``(S, E)``
when what counts depends on the seed (the episodes that both the seed and the reference insert).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from pih_gym.evaluation.grid import EpisodeResult

__all__ = [
    "CONFIDENCE", "CVAR_LEVEL", "REPLICATES", "STATISTICS", "RatioEstimate", "bootstrap_statistic",
    "cvar", "drop_peaks", "hierarchical_bootstrap_ratio", "inserted_peaks", "p95", "row_cvar",
    "row_mean", "row_p95",
]

CVAR_LEVEL = 0.9
"""α of the CVaR: the mean of the worst 1 − α = 10 % of the peaks."""
CONFIDENCE = 0.95
"""Level of every CI here (two-sided percentile interval: the 2.5th to the 97.5th percentile of
the replicates)."""
REPLICATES = 2000
"""Bootstrap replicates of a CI (its ends move by ~0.01 in a ratio between bootstrap seeds)."""


def _finite(values: object) -> np.ndarray:
    a = np.asarray(values, dtype=float).reshape(-1)
    return a[~np.isnan(a)]


def p95(values: object) -> float:
    """The 95th percentile (``np.percentile``, linear) of the non-NaN values; NaN for none."""
    a = _finite(values)
    return float(np.percentile(a, 95)) if a.size else math.nan


def cvar(values: object, level: float = CVAR_LEVEL) -> float:
    """CVaR_level of the non-NaN values (NaN for none): the mean of the worst ``1 − level``
    of the empirical distribution (Rockafellar–Uryasev), ``VaR + Σ (x − VaR)⁺ / ((1 − level)
    n)``, VaR the smallest value with F(VaR) ≥ level. For 1..10 at 0.9: 10; for 1..20: 19.5
    (the mean of the top two); for fewer than 1 / (1 − level) values: the largest."""
    return float(row_cvar(np.asarray(values, dtype=float).reshape(1, -1), level)[0])


def row_mean(a: np.ndarray) -> np.ndarray:
    """Per row of ``a`` (B, N), the mean of the non-NaN values (NaN for none)."""
    count = np.sum(~np.isnan(a), axis=1)
    total = np.nansum(a, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(count > 0, total / np.maximum(count, 1), np.nan)


def row_p95(a: np.ndarray) -> np.ndarray:
    """Per row of ``a`` (B, N), :func:`p95` (NaN for a row without a value)."""
    out = np.full(a.shape[0], np.nan)
    valid = np.any(~np.isnan(a), axis=1)
    if np.any(valid):
        out[valid] = np.nanpercentile(a[valid], 95, axis=1)
    return out


def row_cvar(a: np.ndarray, level: float = CVAR_LEVEL) -> np.ndarray:
    """Per row of ``a`` (B, N), :func:`cvar` (NaN for a row without a value)."""
    if not (isinstance(level, int | float) and 0.0 < level < 1.0):
        raise ValueError(f"level must be a number in (0, 1), got {level!r}")
    a = np.asarray(a, dtype=float)
    if a.shape[1] == 0:
        return np.full(a.shape[0], np.nan)
    n = np.sum(~np.isnan(a), axis=1)
    ordered = np.sort(a, axis=1)  # NaN last
    k = np.ceil(level * n - 1e-9).astype(int)  # 1-based index of VaR
    k = np.clip(k, 1, None)
    rows = np.arange(a.shape[0])
    var = ordered[rows, np.minimum(k, a.shape[1]) - 1]
    excess = np.nansum(np.maximum(a - var[:, None], 0.0), axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        out = var + excess / ((1.0 - level) * np.maximum(n, 1))
    return np.where(n > 0, out, np.nan)


STATISTICS: dict[str, Callable[[np.ndarray], np.ndarray]] = {
    "mean": row_mean, "p95": row_p95, "cvar": row_cvar}
"""Row-wise statistics by name (for :func:`hierarchical_bootstrap_ratio`)."""


def inserted_peaks(results: Sequence[EpisodeResult]) -> np.ndarray:
    """The episode peaks [N] of the inserted episodes among ``results``."""
    return np.array([r.max_force_n for r in results if r.success], dtype=float)


def drop_peaks(results: Sequence[EpisodeResult]) -> np.ndarray:
    """The drop-in peaks [N] of the inserted episodes (NaN where a results file predates the
    column; :func:`p95` and :func:`cvar` skip those)."""
    return np.array([r.drop_peak_n for r in results if r.success], dtype=float)


@dataclass(frozen=True)
class RatioEstimate:
    """A ratio policy / reference, its bootstrap CI and what it was drawn from."""

    point: float
    """The ratio on all seeds and episodes as they are."""
    low: float
    high: float
    """The percentile CI's ends at :data:`CONFIDENCE` (NaN when fewer than half the replicates
    had a ratio)."""
    members: int
    """Training seeds of the policy (rows)."""
    episodes: int
    replicates: int
    """Replicates that gave a finite ratio (both sides had values)."""
    seeds_resampled: bool = True

    @property
    def decidable(self) -> bool:
        """Whether a goal may be judged on the CI: two or more seeds, resampled, and a CI."""
        return self.members >= 2 and self.seeds_resampled and not math.isnan(self.high)

    def format(self, digits: int = 2) -> str:
        """``point (low–high)``, ``—`` for a NaN point."""
        if math.isnan(self.point):
            return "—"
        if math.isnan(self.low):
            return f"{self.point:.{digits}f}"
        return f"{self.point:.{digits}f} ({self.low:.{digits}f}–{self.high:.{digits}f})"


def _check_arrays(policy: object, reference: object) -> tuple[np.ndarray, np.ndarray]:
    mine = np.asarray(policy, dtype=float)
    if mine.ndim != 2 or mine.shape[0] < 1 or mine.shape[1] < 1:
        raise ValueError(f"policy values must be (seeds, episodes) with at least one of each, "
                         f"got shape {mine.shape}")
    theirs = np.asarray(reference, dtype=float)
    if theirs.shape not in ((mine.shape[1],), mine.shape):
        raise ValueError(f"reference values must be (episodes,) = ({mine.shape[1]},) or the "
                         f"policy's shape {mine.shape}, got {theirs.shape}")
    return mine, theirs


def hierarchical_bootstrap_ratio(policy: object, reference: object, statistic: str = "p95", *,
                                 replicates: int = REPLICATES, confidence: float = CONFIDENCE,
                                 resample_seeds: bool = True, seed: int = 0,
                                 difference: bool = False) -> RatioEstimate:
    """``statistic(policy pooled) / statistic(reference)`` with its paired hierarchical
    bootstrap CI (module docstring); ``difference=True``: policy − reference instead.

    Args:
        policy: (S, E) values of S seeds on E episodes (NaN: does not count).
        reference: (E,) or (S, E) values on the same episodes.
        statistic: ``"mean"``, ``"p95"`` or ``"cvar"`` (:data:`STATISTICS`).
        replicates: bootstrap replicates (≥ 100; default :data:`REPLICATES`).
        confidence: the CI's level, in (0, 1) (default :data:`CONFIDENCE`, 95 %).
        resample_seeds: False: the seeds fixed, the episodes alone resampled.
        seed: the bootstrap's random seed (the same seed: the same CI).
    """
    _check_bootstrap(statistic, replicates, confidence)
    mine, theirs = _check_arrays(policy, reference)
    stat = STATISTICS[statistic]
    n_seeds, n_episodes = mine.shape

    def combine(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        if difference:
            return a - b
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(b != 0.0, a / np.where(b != 0.0, b, 1.0), np.nan)

    point = combine(stat(mine.reshape(1, -1)), stat(theirs.reshape(1, -1)))[0]
    rng = np.random.default_rng(seed)
    ratios = np.empty(replicates)
    chunk = max(1, 2_000_000 // max(1, n_seeds * n_episodes))
    for start in range(0, replicates, chunk):
        b = min(chunk, replicates - start)
        episodes = rng.integers(0, n_episodes, (b, n_episodes))
        seeds = rng.integers(0, n_seeds, (b, n_seeds)) if resample_seeds else \
            np.broadcast_to(np.arange(n_seeds), (b, n_seeds))
        drawn = mine[seeds[:, :, None], episodes[:, None, :]].reshape(b, -1)
        if theirs.ndim == 1:
            drawn_ref = theirs[episodes]
        else:
            drawn_ref = theirs[seeds[:, :, None], episodes[:, None, :]].reshape(b, -1)
        ratios[start:start + b] = combine(stat(drawn), stat(drawn_ref))
    low, high, count = _percentile_ci(ratios, confidence)
    return RatioEstimate(point=float(point), low=low, high=high, members=n_seeds,
                         episodes=n_episodes, replicates=count, seeds_resampled=resample_seeds)


def _check_bootstrap(statistic: str, replicates: object, confidence: object) -> None:
    if statistic not in STATISTICS:
        raise ValueError(f"statistic must be one of {sorted(STATISTICS)}, got {statistic!r}")
    if not (isinstance(replicates, int) and replicates >= 100):
        raise ValueError(f"replicates must be an integer >= 100, got {replicates!r}")
    if not (isinstance(confidence, float) and 0.0 < confidence < 1.0):
        raise ValueError(f"confidence must be a number in (0, 1), got {confidence!r}")


def _percentile_ci(replicates: np.ndarray, confidence: float) -> tuple[float, float, int]:
    """The two-sided percentile CI ``(low, high)`` at ``confidence`` of the finite replicates
    and their count; NaN ends when fewer than half of them are finite."""
    finite = replicates[np.isfinite(replicates)]
    tail = 50.0 * (1.0 - confidence)
    if finite.size >= 0.5 * replicates.size:
        low, high = (float(v) for v in np.percentile(finite, [tail, 100.0 - tail]))
    else:
        low = high = math.nan
    return low, high, int(finite.size)


def bootstrap_statistic(values: object, statistic: str = "p95", *,
                        replicates: int = REPLICATES, confidence: float = CONFIDENCE,
                        resample_seeds: bool = True, seed: int = 0) -> RatioEstimate:
    """``statistic`` of one policy's values pooled over seeds and episodes, with the
    hierarchical bootstrap CI of :func:`hierarchical_bootstrap_ratio` without a reference
    (each replicate draws the seeds, then once for all of them the episodes, with
    replacement): e.g. the per-insertion p95 peak [N] of a policy with its 95 % CI.

    Args:
        values: (S, E) values of S seeds on E episodes, or (E,) for one seed (NaN: does not
            count, e.g. a non-inserted episode's peak for a per-insertion statistic).
        statistic: ``"mean"``, ``"p95"`` or ``"cvar"`` (:data:`STATISTICS`; default p95).
        replicates: bootstrap replicates (≥ 100; default :data:`REPLICATES`).
        confidence: the CI's level in (0, 1) (default :data:`CONFIDENCE`, 95 %).
        resample_seeds: False: the seeds fixed, the episodes alone resampled.
        seed: the bootstrap's random seed (the same seed: the same CI).

    Returns a :class:`RatioEstimate` whose ``point`` is the statistic itself (in the values'
    unit), NaN without any value.
    """
    _check_bootstrap(statistic, replicates, confidence)
    mine = np.asarray(values, dtype=float)
    if mine.ndim == 1:
        mine = mine.reshape(1, -1)
    if mine.ndim != 2 or mine.shape[0] < 1 or mine.shape[1] < 1:
        raise ValueError(f"values must be (seeds, episodes) or (episodes,) with at least one "
                         f"of each, got shape {np.shape(values)}")
    stat = STATISTICS[statistic]
    n_seeds, n_episodes = mine.shape
    point = stat(mine.reshape(1, -1))[0]
    rng = np.random.default_rng(seed)
    draws = np.empty(replicates)
    chunk = max(1, 2_000_000 // (n_seeds * n_episodes))
    for start in range(0, replicates, chunk):
        b = min(chunk, replicates - start)
        episodes = rng.integers(0, n_episodes, (b, n_episodes))
        seeds = rng.integers(0, n_seeds, (b, n_seeds)) if resample_seeds else \
            np.broadcast_to(np.arange(n_seeds), (b, n_seeds))
        draws[start:start + b] = stat(mine[seeds[:, :, None], episodes[:, None, :]]
                                      .reshape(b, -1))
    low, high, count = _percentile_ci(draws, confidence)
    return RatioEstimate(point=float(point), low=low, high=high, members=n_seeds,
                         episodes=n_episodes, replicates=count, seeds_resampled=resample_seeds)
