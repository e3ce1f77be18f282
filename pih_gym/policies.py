"""Policies for ``pih_gym/PegInHole-v0`` behind one predict interface (SB3's ``PolicyPredictor``).

Every policy has ``predict(observation, state=None, episode_start=None, deterministic=True) ->
(action, state)``, so :func:`stable_baselines3.common.evaluation.evaluate_policy` accepts it. A
batched observation ``(n, obs_dim)`` gives a batched action ``(n, act_dim)``.

Baselines (constant stiffness, paper Sec. III-C; conventions of :mod:`pih_gym.stiffness`: world
axes at the tip, z up, wrench = what the environment applies to the peg). Each is built from the
env's :class:`~pih_gym.envs.config.PegInHoleConfig` and turned into an action with
``config.action.from_stiffness(K)``; a mode that cannot express K raises ``ValueError`` naming
the policy and the mode:

* ``analytic`` — the paper's design, eq. (equation_kinvyrx): ``C[y, r_x] = −C[x, r_y] =
  −δ_set / (k_zz l_set ΔL)`` with ``l_set`` the centre-of-pressure distance at ``δ_set`` (default
  5 mm, the paper's ±5 mm) and ΔL = ``config.command_depth_m``; upper triangular, only
  ``k_{x r_y}`` and ``k_{y r_x}`` non-zero. Modes ``offdiag``, ``paper``, ``offdiag+diag``.
* ``rcc`` — the paper's RCC-like baseline: a diagonal K whose compliance centre is the tip, so a
  lateral force displaces the position without changing the posture. Translational diagonal as
  the config's, rotational diagonal raised to the top of ``action.rotational_diagonal``.
  Only ``offdiag+diag`` can express it (the other modes fix the diagonal).
* ``symmetric`` — a positive-definite symmetric K aiming at the same induction: per pair
  (x, r_y) and (y, r_x) the coupling ``k_n`` whose compliance cross term equals the analytic
  design's (:func:`symmetric_coupling_for_compliance`), clipped to the mode's PD margin. Mode
  ``symmetric``.
* ``diagonal-zero`` — the config's diagonal, all off-diagonals 0. Every mode whose diagonal range
  contains the config's diagonal.

:func:`load_policy` returns a baseline by name, or wraps a saved SB3 model (PPO or SAC ``.zip``,
with ``vecnormalize.pkl`` beside it applied to observations when present).
"""

from __future__ import annotations

import json
import math
import pickle
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from pih_gym import stiffness as st
from pih_gym.envs.actions import SYMMETRIC_PAIRS
from pih_gym.envs.config import PegInHoleConfig

__all__ = [
    "BASELINES", "DEFAULT_DELTA_SET_M", "POLICY_MODES", "SB3Policy", "StiffnessPolicy",
    "SymmetricCoupling", "analytic_stiffness", "baseline_policy", "diagonal_zero_stiffness",
    "is_baseline", "load_policy", "policy_action_mode", "policy_env_kwargs", "rcc_stiffness",
    "symmetric_coupling_for_compliance", "symmetric_design", "symmetric_stiffness",
]

DEFAULT_DELTA_SET_M = 0.005
"""δ_set of the analytic and symmetric designs: the paper's largest expected error, ±5 mm [m]."""

POLICY_MODES: dict[str, str] = {
    "analytic": "offdiag",
    "rcc": "offdiag+diag",
    "symmetric": "symmetric",
    "diagonal-zero": "offdiag",
}
"""Action mode the evaluation uses for each baseline by default. The physics are the same in
every mode; only the action → K mapping differs."""

MODEL_ENV_KWARGS_FILE = "env_kwargs.json"
"""Optional JSON file beside a saved model: the env keyword arguments it was trained with
(``action_mode``, ``observe_velocity``, …); the evaluation builds its envs with them."""
VECNORMALIZE_FILE = "vecnormalize.pkl"


# ----------------------------------------------------------------------------- designs
def analytic_stiffness(config: PegInHoleConfig,
                       delta_set_m: float = DEFAULT_DELTA_SET_M) -> np.ndarray:
    """The paper's analytic design for the config's peg, hole, ΔL and diagonal (6, 6)."""
    scene = config.scene
    return st.analytic_design_for_peg(delta_set_m, scene.peg_radius_m, scene.hole_radius_m,
                                      command_depth_m=config.command_depth_m,
                                      diagonal=config.action.diagonal)


def rcc_stiffness(config: PegInHoleConfig) -> np.ndarray:
    """RCC-like diagonal K (6, 6): compliance centre at the tip (no coupling between position and
    posture), translational diagonal = the config's, rotational diagonal = the top of
    ``config.action.rotational_diagonal`` so the posture holds while the position yields."""
    diagonal = np.array(config.action.diagonal, dtype=float)
    diagonal[3:] = config.action.rotational_diagonal[1]
    return np.diag(diagonal)


def diagonal_zero_stiffness(config: PegInHoleConfig) -> np.ndarray:
    """``diag(config.action.diagonal)``: no off-diagonal term (6, 6)."""
    return np.diag(np.array(config.action.diagonal, dtype=float))


def symmetric_coupling_for_compliance(k_a: float, k_b: float, c_ab: float) -> float:
    """Coupling ``k_n`` of a symmetric 2×2 stiffness ``[[k_a, k_n], [k_n, k_b]]`` whose
    compliance cross term is ``c_ab`` — the positive-definite root.

    The inverse of the block has ``C_ab = −k_n / (k_a k_b − k_n²)``, so ``k_n`` solves
    ``c_ab k_n² − k_n − c_ab k_a k_b = 0``:
    ``k_n = (1 − sqrt(1 + 4 c_ab² k_a k_b)) / (2 c_ab)`` (``k_n = 0`` for ``c_ab = 0``).
    This root always satisfies ``k_n² < k_a k_b`` (eq. lambda6: with ``s = sqrt(1 + 4 c² k_a k_b)``,
    ``(s − 1)² < s² − 1``); the other root never does. Any cross compliance is reachable, but
    ``k_n² → k_a k_b`` as ``|c_ab| → ∞`` and the direct compliances
    ``C_aa = k_b / (k_a k_b − k_n²)``, ``C_bb = k_a / (…)`` grow with it: the symmetric design
    buys its cross term by softening both axes. Units: ``k_a k_b`` and ``k_n²`` alike
    (e.g. N/m · N·m/rad and (N/rad)²), ``c_ab`` their reciprocal's square root (1/N).
    """
    a = float(k_a)
    b = float(k_b)
    c = float(c_ab)
    if not (math.isfinite(a) and math.isfinite(b) and a > 0.0 and b > 0.0):
        raise ValueError(f"k_a and k_b must be positive finite, got {k_a!r}, {k_b!r}")
    if not math.isfinite(c):
        raise ValueError(f"c_ab must be finite, got {c_ab!r}")
    if c == 0.0:
        return 0.0
    # (1 − s) / (2c) = −2 c a b / (1 + s): the second form has no cancellation for small c.
    return -2.0 * c * a * b / (1.0 + math.sqrt(1.0 + 4.0 * c * c * a * b))


@dataclass(frozen=True)
class SymmetricCoupling:
    """One coupling of the symmetric design: the pair (row, col) and its numbers."""

    pair: tuple[int, int]
    target_compliance: float
    """The analytic design's compliance cross term ``C[row, col]`` [1/N]."""
    k_n_exact: float
    """The PD root of :func:`symmetric_coupling_for_compliance` [N/rad]."""
    limit: float
    """The mode's bound ``symmetric_margin · sqrt(k_ii k_jj)`` [N/rad]."""
    k_n: float
    """``k_n_exact`` clipped to ±limit: the value used [N/rad]."""
    achieved_compliance: float
    """``C[row, col]`` of the symmetric K with ``k_n`` [1/N]."""

    @property
    def clipped(self) -> bool:
        return abs(self.k_n_exact) > self.limit


def symmetric_design(config: PegInHoleConfig, delta_set_m: float = DEFAULT_DELTA_SET_M
                     ) -> tuple[np.ndarray, tuple[SymmetricCoupling, ...]]:
    """Symmetric PD K (6, 6) matching the analytic design's cross compliances ``C[x, r_y]`` and
    ``C[y, r_x]`` per 2×2 block (the blocks are decoupled: each pair shares no index with the
    other), each ``k_n`` clipped to the ``symmetric`` mode's margin; and the per-pair numbers."""
    target = st.compliance(analytic_stiffness(config, delta_set_m))
    diagonal = np.array(config.action.diagonal, dtype=float)
    k = np.diag(diagonal)
    couplings = []
    for r, c in SYMMETRIC_PAIRS:
        k_a, k_b = diagonal[r], diagonal[c]
        exact = symmetric_coupling_for_compliance(k_a, k_b, target[r, c])
        limit = config.action.symmetric_margin * math.sqrt(k_a * k_b)
        k_n = float(np.clip(exact, -limit, limit))
        k[r, c] = k[c, r] = k_n
        couplings.append(SymmetricCoupling((r, c), float(target[r, c]), exact, limit, k_n,
                                           -k_n / (k_a * k_b - k_n * k_n)))
    st.require_positive_definite(k)
    return k, tuple(couplings)


def symmetric_stiffness(config: PegInHoleConfig,
                        delta_set_m: float = DEFAULT_DELTA_SET_M) -> np.ndarray:
    """The K of :func:`symmetric_design`."""
    return symmetric_design(config, delta_set_m)[0]


BASELINES: dict[str, Callable[[PegInHoleConfig], np.ndarray]] = {
    "analytic": analytic_stiffness,
    "rcc": rcc_stiffness,
    "symmetric": symmetric_stiffness,
    "diagonal-zero": diagonal_zero_stiffness,
}
"""Baseline name → stiffness design from the env config."""


# ----------------------------------------------------------------------------- policies
def _batched(action: np.ndarray, observation: Any) -> np.ndarray:
    obs = np.asarray(observation)
    if obs.ndim >= 2:
        return np.tile(action, (obs.shape[0], 1))
    return action.copy()


class StiffnessPolicy:
    """A constant stiffness K as a constant action of the env's action mode.

    Args:
        name: the policy's name (for messages and result tables).
        stiffness: the 6×6 K.
        config: the env's config (``env.unwrapped.config``); its ``action`` gives the mode.

    Raises ``ValueError`` naming the policy and the mode if the mode cannot express K.
    """

    def __init__(self, name: str, stiffness: np.ndarray, config: PegInHoleConfig) -> None:
        self.name = name
        self.mode = config.action.mode
        self.stiffness = np.array(stiffness, dtype=float)
        try:
            action = config.action.from_stiffness(self.stiffness)
        except ValueError as exc:
            raise ValueError(f"policy {name!r} cannot be expressed in action mode "
                             f"{self.mode!r}: {exc}") from exc
        self.action = np.asarray(action, dtype=np.float32)  # (act_dim,)

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        """The constant action, shape ``(act_dim,)`` or ``(n, act_dim)`` for ``(n, obs_dim)``."""
        return _batched(self.action, observation), state

    def __repr__(self) -> str:
        return f"StiffnessPolicy({self.name!r}, mode={self.mode!r})"


def baseline_policy(name: str, config: PegInHoleConfig, **design_kwargs: Any) -> StiffnessPolicy:
    """A baseline by name (:data:`BASELINES`) for the env config; ``design_kwargs`` go to the
    design (``delta_set_m`` for ``analytic`` and ``symmetric``)."""
    if name not in BASELINES:
        raise ValueError(f"unknown baseline {name!r}; choose from {sorted(BASELINES)}")
    return StiffnessPolicy(name, BASELINES[name](config, **design_kwargs), config)


class SB3Policy:
    """A saved SB3 model (PPO or SAC), observations normalised by its ``VecNormalize`` if any."""

    def __init__(self, model: Any, name: str, vecnormalize: Any | None = None) -> None:
        self.model = model
        self.name = name
        self.vecnormalize = vecnormalize

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        obs = np.asarray(observation, dtype=np.float32)
        if self.vecnormalize is not None:
            obs = self.vecnormalize.normalize_obs(obs)
        return self.model.predict(obs, state=state, episode_start=episode_start,
                                  deterministic=deterministic)

    def __repr__(self) -> str:
        algo = type(self.model).__name__
        return f"SB3Policy({self.name!r}, {algo}, vecnormalize={self.vecnormalize is not None})"


def is_baseline(name_or_path: str | Path) -> bool:
    return str(name_or_path) in BASELINES


def _model_path(name_or_path: str | Path) -> Path:
    path = Path(name_or_path)
    if path.is_file():
        return path
    if path.is_dir():  # a run, checkpoint or pretrained directory: its model.zip
        if (path / "model.zip").is_file():
            return path / "model.zip"
        raise FileNotFoundError(f"directory {str(name_or_path)!r} holds no model.zip")
    if path.suffix != ".zip" and path.with_suffix(".zip").is_file():
        return path.with_suffix(".zip")
    if path.suffix == ".zip" or len(path.parts) > 1:
        raise FileNotFoundError(f"model file not found: {str(name_or_path)!r}")
    raise ValueError(f"unknown policy {str(name_or_path)!r}: not a baseline "
                     f"({', '.join(BASELINES)}) nor a path to a saved SB3 model (.zip)")


def policy_env_kwargs(name_or_path: str | Path) -> dict[str, Any]:
    """Env keyword arguments a policy needs: ``{"action_mode": POLICY_MODES[name]}`` for a
    baseline; for a saved model the contents of ``env_kwargs.json`` beside it (if any)."""
    if is_baseline(name_or_path):
        return {"action_mode": POLICY_MODES[str(name_or_path)]}
    path = _model_path(name_or_path)
    sidecar = path.parent / MODEL_ENV_KWARGS_FILE
    if sidecar.is_file():
        kwargs = json.loads(sidecar.read_text())
        if not isinstance(kwargs, dict):
            raise ValueError(f"{sidecar} must hold a JSON object, got {type(kwargs).__name__}")
        return {k: tuple(v) if isinstance(v, list) else v for k, v in kwargs.items()}
    return {}


def policy_action_mode(name_or_path: str | Path) -> str | None:
    """The action mode a policy is evaluated in (None: the env's default)."""
    return policy_env_kwargs(name_or_path).get("action_mode")


def _load_sb3(path: Path) -> Any:
    from stable_baselines3 import PPO, SAC

    errors = []
    for algo in (PPO, SAC):
        try:
            return algo.load(str(path), device="cpu")
        except Exception as exc:  # the other loader may succeed
            errors.append(f"{algo.__name__}: {type(exc).__name__}: {exc}")
    raise ValueError(f"{str(path)!r} is neither a PPO nor a SAC model ({'; '.join(errors)})")


def load_policy(name_or_path: str | Path, env: Any, **design_kwargs: Any
                ) -> StiffnessPolicy | SB3Policy:
    """A baseline by name for ``env`` (its ``unwrapped.config``), or the SB3 model at a path.

    For a model, ``vecnormalize.pkl`` in the same directory (SB3's ``VecNormalize.save``) is
    loaded when present and normalises observations (statistics frozen). The model's action and
    observation shapes must match the env's (``ValueError`` otherwise). Unknown names raise
    ``ValueError``; a missing ``.zip`` raises ``FileNotFoundError``.
    """
    if is_baseline(name_or_path):
        return baseline_policy(str(name_or_path), env.unwrapped.config, **design_kwargs)
    path = _model_path(name_or_path)
    model = _load_sb3(path)
    for what in ("action_space", "observation_space"):
        ours, theirs = getattr(env, what).shape, getattr(model, what).shape
        if ours != theirs:
            raise ValueError(f"model {str(path)!r} has {what} shape {theirs}, the env {ours} "
                             f"(action mode / observation flags differ; see "
                             f"{MODEL_ENV_KWARGS_FILE})")
    vecnormalize = None
    stats = path.parent / VECNORMALIZE_FILE
    if stats.is_file():
        with stats.open("rb") as handle:
            vecnormalize = pickle.load(handle)  # the user's own training output
        vecnormalize.training = False
    return SB3Policy(model, path.stem, vecnormalize)
