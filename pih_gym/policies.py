"""Policies for ``pih_gym/PegInHole-v0`` behind one predict interface (SB3's ``PolicyPredictor``).

Every policy has ``predict(observation, state=None, episode_start=None, deterministic=True) ->
(action, state)``, so :func:`stable_baselines3.common.evaluation.evaluate_policy` accepts it. A
batched observation ``(n, obs_dim)`` gives a batched action ``(n, act_dim)``.

* :class:`StiffnessPolicy` — a constant K as a constant action of the env's action mode; the
  baselines (:data:`BASELINES`: ``analytic``, ``rcc``, ``symmetric``, ``diagonal-zero``, designed
  in :mod:`pih_gym.designs`, re-exported here) by :func:`baseline_policy`. A mode that cannot
  express K raises ``ValueError`` naming the policy and the mode: ``analytic`` needs ``offdiag``,
  ``paper`` or ``offdiag+diag``; ``rcc`` only ``offdiag+diag`` (the other modes fix the
  diagonal); ``symmetric`` the mode ``symmetric``; ``diagonal-zero`` every mode whose diagonal
  range contains the config's diagonal.
* :class:`SB3Policy` — a saved SB3 model (PPO or SAC ``.zip``, with ``vecnormalize.pkl`` beside
  it applied to observations when present; the files of :mod:`pih_gym.artifacts`).

:func:`load_policy` returns a baseline by name, or wraps a saved SB3 model.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from pih_gym.artifacts import (
    ENV_KWARGS_FILE,
    load_model,
    load_vecnormalize,
    model_file,
    read_env_kwargs,
)
from pih_gym.designs import (
    BASELINES,
    DEFAULT_DELTA_SET_M,
    SymmetricCoupling,
    analytic_stiffness,
    diagonal_zero_stiffness,
    rcc_stiffness,
    symmetric_coupling_for_compliance,
    symmetric_design,
    symmetric_stiffness,
)
from pih_gym.envs.config import PegInHoleConfig
from pih_gym.execution import set_torch_threads

__all__ = [
    "BASELINES", "DEFAULT_DELTA_SET_M", "DESIGN_PARAMETERS", "POLICY_MODES", "SCHEDULE_FLAG",
    "SB3Policy", "StiffnessPolicy", "SymmetricCoupling", "analytic_stiffness", "baseline_policy",
    "baseline_schedule", "diagonal_zero_stiffness", "is_baseline", "load_policy", "parse_baseline",
    "policy_action_mode", "policy_env_kwargs", "rcc_stiffness",
    "symmetric_coupling_for_compliance", "symmetric_design", "symmetric_stiffness",
]

POLICY_MODES: dict[str, str] = {
    "analytic": "offdiag",
    "rcc": "offdiag+diag",
    "symmetric": "symmetric",
    "diagonal-zero": "offdiag",
}
"""Action mode the evaluation uses for each baseline by default. The physics are the same in
every mode; only the action → K mapping differs."""

DESIGN_PARAMETERS: dict[str, dict[str, tuple[str, float]]] = {
    "analytic": {"delta_set_mm": ("delta_set_m", 1e-3)},
    "symmetric": {"delta_set_mm": ("delta_set_m", 1e-3)},
}
"""Per baseline, the parameters its name may carry (:func:`parse_baseline`): name parameter →
(the design's keyword, the factor from the name's unit to the keyword's)."""


SCHEDULE_FLAG = "scheduled"
"""The flag of ``analytic:scheduled``: the design with the controller's 1 kHz entry schedule
(:class:`~pih_gym.envs.config.StiffnessScheduleConfig`)."""
SCHEDULE_PARAMETERS: dict[str, tuple[str, float]] = {
    "scale_max": ("schedule_scale_max", 1.0), "lever_mm": ("schedule_lever_m", 1e-3)}
"""Parameters ``analytic:scheduled`` may carry besides δ_set → (the schedule's config field,
the factor from the name's unit to the field's)."""


def _parse(name: str) -> tuple[str, dict[str, float], dict[str, Any] | None]:
    """``(base, design keywords, the stiffness_schedule section or None)`` of a name."""
    base, sep, rest = str(name).partition(":")
    if base not in BASELINES:
        raise ValueError(f"unknown baseline {base!r}; choose from {sorted(BASELINES)}")
    if not sep:
        return base, {}, None
    allowed = DESIGN_PARAMETERS.get(base, {})
    if not allowed:
        raise ValueError(f"baseline {base!r} takes no parameters, got {name!r}")
    parts = [part.strip() for part in rest.split(",")]
    scheduled = base == "analytic" and SCHEDULE_FLAG in parts
    if scheduled and parts.count(SCHEDULE_FLAG) > 1:
        raise ValueError(f"baseline {name!r} gives {SCHEDULE_FLAG} twice")
    parts = [part for part in parts if part != SCHEDULE_FLAG]
    if scheduled:
        allowed = {**allowed, **{key: (key, factor)
                                 for key, (_, factor) in SCHEDULE_PARAMETERS.items()}}
    kwargs: dict[str, float] = {}
    for part in parts:
        key, eq, text = (field.strip() for field in part.partition("="))
        if not eq or key not in allowed:
            flag = f", or the flag {SCHEDULE_FLAG!r}" if base == "analytic" else ""
            raise ValueError(f"baseline {name!r}: {part!r} is not key=value with a key of "
                             f"{sorted(allowed)}{flag} (e.g. {base}:{next(iter(allowed))}=7)")
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not math.isfinite(value) or value <= 0.0:
            raise ValueError(f"baseline {name!r}: {key} must be a finite number > 0, "
                             f"got {text!r}")
        keyword, factor = allowed[key]
        if keyword in kwargs:
            raise ValueError(f"baseline {name!r} gives {key} twice")
        kwargs[keyword] = value * factor
    schedule = None
    if scheduled:
        schedule = {"scheduled": True}
        if "delta_set_m" in kwargs:  # else the env's design δ_set (design_delta_set_m)
            schedule["schedule_delta_set_m"] = kwargs["delta_set_m"]
        for key, (field_name, _) in SCHEDULE_PARAMETERS.items():
            if key in kwargs:
                schedule[field_name] = kwargs.pop(key)
    return base, kwargs, schedule


def parse_baseline(name: str) -> tuple[str, dict[str, float]]:
    """A baseline name and its design keywords: ``"analytic"`` → ``("analytic", {})``,
    ``"analytic:delta_set_mm=7"`` → ``("analytic", {"delta_set_m": 0.007})``.

    Parameters follow the first ``:`` as ``key=value`` separated by commas; the keys of a baseline
    are those of :data:`DESIGN_PARAMETERS` (δ_set in mm for ``analytic`` and ``symmetric``; the
    others take none), each value a finite number > 0. ``analytic`` also takes the flag
    ``scheduled`` (``analytic:scheduled``, ``analytic:scheduled,delta_set_mm=6,scale_max=1.5``,
    ``analytic:scheduled,lever_mm=8.9``): the same design, run with the controller's entry
    schedule (:func:`baseline_schedule`).
    Raises ``ValueError`` naming the bad part.
    """
    base, kwargs, _ = _parse(name)
    return base, kwargs


def baseline_schedule(name: str) -> dict[str, Any] | None:
    """The ``stiffness_schedule`` section a baseline runs with (None: none):
    ``analytic:scheduled`` → ``{"scheduled": True}`` (the env's design δ_set,
    ``design_delta_set_m``), ``analytic:scheduled,delta_set_mm=D`` adds
    ``"schedule_delta_set_m": D mm``; ``schedule_scale_max`` comes from
    ``scale_max`` and ``schedule_lever_m`` from ``lever_mm`` [mm]."""
    return _parse(name)[2]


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
    """A baseline by name (:data:`BASELINES`, with parameters as in :func:`parse_baseline`) for
    the env config; ``design_kwargs`` go to the design on top of the name's (``delta_set_m`` for
    ``analytic`` and ``symmetric``)."""
    base, named, schedule = _parse(name)
    if schedule is not None:
        given = config.stiffness_schedule
        wrong = {key: getattr(given, key) for key, value in schedule.items()
                 if getattr(given, key) != value}
        if wrong:
            raise ValueError(f"policy {name!r} runs with the controller's stiffness schedule "
                             f"{schedule}, the env has {wrong}: make the env with "
                             f"gym.make(env_id, **policy_env_kwargs({name!r}))")
    stiffness = BASELINES[base](config, **{**named, **design_kwargs})
    try:
        return StiffnessPolicy(name, stiffness, config)
    except ValueError as exc:
        mode = POLICY_MODES[base]
        raise ValueError(f"{exc}; make the env with action_mode={mode!r} (gym.make(env_id, "
                         f"action_mode={mode!r}), or gym.make(env_id, "
                         f"**policy_env_kwargs({name!r})))") from exc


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
    """Whether a policy names a baseline (:data:`BASELINES`), with or without parameters
    (``analytic:delta_set_mm=7``; :func:`parse_baseline` checks them)."""
    return str(name_or_path).partition(":")[0] in BASELINES


def _model_path(name_or_path: str | Path) -> Path:
    try:
        return model_file(name_or_path)
    except FileNotFoundError:
        path = Path(name_or_path)
        if path.exists() or path.suffix == ".zip" or len(path.parts) > 1:
            raise
    from pih_gym.artifacts import pretrained_models

    shipped = ", ".join(pretrained_models()) or "none installed"
    raise ValueError(f"unknown policy {str(name_or_path)!r}: not a baseline "
                     f"({', '.join(BASELINES)}), a shipped model ({shipped}) nor a path to a "
                     f"saved SB3 model (.zip)")


def policy_env_kwargs(name_or_path: str | Path) -> dict[str, Any]:
    """Env keyword arguments a policy needs: ``{"action_mode": POLICY_MODES[name]}`` for a
    baseline (its parameters checked, :func:`parse_baseline`); for a saved model the contents
    of ``env_kwargs.json`` beside it (if any)."""
    if is_baseline(name_or_path):
        base, _, schedule = _parse(str(name_or_path))
        kwargs: dict[str, Any] = {"action_mode": POLICY_MODES[base]}
        if schedule is not None:
            kwargs["stiffness_schedule"] = schedule
        return kwargs
    return read_env_kwargs(_model_path(name_or_path))


def policy_action_mode(name_or_path: str | Path) -> str | None:
    """The action mode a policy is evaluated in (None: the env's default)."""
    return policy_env_kwargs(name_or_path).get("action_mode")


def load_policy(name_or_path: str | Path, env: Any, *, torch_threads: int | None = 1,
                **design_kwargs: Any) -> StiffnessPolicy | SB3Policy:
    """A baseline by name for ``env`` (its ``unwrapped.config``), or the SB3 model at a path.

    For a model, ``vecnormalize.pkl`` in the same directory (SB3's ``VecNormalize.save``) is
    loaded when present and normalises observations (statistics frozen). The env must be made
    with the model's keyword arguments, ``gym.make(env_id, **policy_env_kwargs(path))``: its
    action and observation shapes must match the model's (``ValueError`` printing that call and
    the action mode otherwise). Unknown names raise ``ValueError``; a missing ``.zip`` raises
    ``FileNotFoundError``.

    Loading a model **sets this process's torch thread count** to ``torch_threads``
    (``torch.set_num_threads``, for every later torch call too): one thread makes a ``predict``
    of these small MLPs ~100× faster than torch's default on a 2-core machine (0.21 ms against
    26 ms). Pass None to leave torch's setting alone. Baselines use no torch.
    """
    if is_baseline(name_or_path):
        return baseline_policy(str(name_or_path), env.unwrapped.config, **design_kwargs)
    path = _model_path(name_or_path)
    if torch_threads is not None:
        set_torch_threads(torch_threads)
    model = load_model(path)
    for what in ("action_space", "observation_space"):
        ours, theirs = getattr(env, what).shape, getattr(model, what).shape
        if ours != theirs:
            needed = read_env_kwargs(path)
            mode = needed.get("action_mode", "the env's default")
            raise ValueError(
                f"model {str(path)!r} has {what} shape {theirs}, the env {ours}: make the env "
                f"with the model's keyword arguments (action mode {mode!r}, observation "
                f"flags; its {ENV_KWARGS_FILE}): gym.make(env_id, **policy_env_kwargs(path)) "
                f"with pih_gym.policies.policy_env_kwargs, i.e. gym.make(env_id, "
                f"action_mode={mode!r}, ...)")
    return SB3Policy(model, path.stem, load_vecnormalize(path))
