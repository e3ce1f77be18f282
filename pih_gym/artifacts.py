"""A saved model's files and how they are read: one place for the policies, training and the
evaluation.

A model directory (a training run's root, its ``best/`` or one of its checkpoints)::

    model.zip           SB3 ``model.save`` of a PPO or SAC model
    vecnormalize.pkl    SB3 ``VecNormalize.save``: observation statistics (when the run normalises)
    env_kwargs.json     the env keyword arguments the policy needs (action mode, observation flags)
    model.json          algorithm, env id, policy interface, seed, ``num_timesteps``
    replay_buffer.pkl   SAC's replay buffer (checkpoints of off-policy runs only)

:mod:`pih_gym.training.checkpoints` writes them; :func:`model_file`, :func:`read_env_kwargs`,
:func:`read_model_meta`, :func:`load_model` and :func:`load_vecnormalize` read them.

The shipped models (``training/pretrained/<name>/`` in the repository, installed as
``pih_gym/pretrained/<name>/`` by the wheel) are found by name: :func:`pretrained_models`, and
:func:`model_file` takes a bare name such as ``ppo_paper_20mm`` where no such file or
directory exists.
"""

from __future__ import annotations

import json
import pickle
from pathlib import Path
from typing import Any

__all__ = [
    "ENV_KWARGS_FILE", "MODEL_FILE", "MODEL_META_FILE", "REPLAY_BUFFER_FILE",
    "VECNORMALIZE_FILE", "load_model", "load_vecnormalize", "model_file", "pretrained_models",
    "read_env_kwargs", "read_model_meta",
]

MODEL_FILE = "model.zip"
"""The SB3 model (``model.save``)."""
VECNORMALIZE_FILE = "vecnormalize.pkl"
"""``VecNormalize`` statistics beside a model; applied to its observations when present."""
ENV_KWARGS_FILE = "env_kwargs.json"
"""Optional JSON object beside a model: the env keyword arguments it was trained with
(``action_mode``, ``observe_velocity``, …); the evaluation builds its envs with them."""
MODEL_META_FILE = "model.json"
"""What :mod:`pih_gym.training` records about a model: algo, env id, policy interface, seed."""
REPLAY_BUFFER_FILE = "replay_buffer.pkl"
"""SAC's replay buffer in a checkpoint."""


def pretrained_roots() -> tuple[Path, ...]:
    """Where shipped models live: ``pih_gym/pretrained`` of an installed wheel, then
    ``training/pretrained`` of a source checkout (the editable install's)."""
    here = Path(__file__).resolve().parent
    return here / "pretrained", here.parent / "training" / "pretrained"


def pretrained_models() -> dict[str, Path]:
    """Name → directory of every shipped model (a directory holding ``model.zip``), sorted by
    name; the first root of :func:`pretrained_roots` that has a name wins."""
    found: dict[str, Path] = {}
    for root in pretrained_roots():
        if root.is_dir():
            for directory in sorted(root.iterdir()):
                if (directory / MODEL_FILE).is_file():
                    found.setdefault(directory.name, directory)
    return dict(sorted(found.items()))


def model_file(path: str | Path) -> Path:
    """The model a path names: the file itself, a directory's ``model.zip``, the path with
    ``.zip`` appended (SB3 saves ``name`` as ``name.zip``), or, for a bare name that is none of
    these, the shipped model of that name (:func:`pretrained_models`); ``FileNotFoundError``
    otherwise."""
    given = Path(path)
    if given.is_file():
        return given
    if given.is_dir():  # a run, checkpoint or pretrained directory
        if (given / MODEL_FILE).is_file():
            return given / MODEL_FILE
        raise FileNotFoundError(f"directory {str(path)!r} holds no {MODEL_FILE}")
    if given.suffix != ".zip" and given.with_suffix(".zip").is_file():
        return given.with_suffix(".zip")
    if len(given.parts) == 1 and str(given) in (shipped := pretrained_models()):
        return shipped[str(given)] / MODEL_FILE
    raise FileNotFoundError(f"model file not found: {str(path)!r}")


def read_env_kwargs(model_path: str | Path) -> dict[str, Any]:
    """``env_kwargs.json`` beside a model (lists as tuples, as the env configs take them); ``{}``
    without one; ``ValueError`` when it holds no JSON object."""
    sidecar = Path(model_path).parent / ENV_KWARGS_FILE
    if not sidecar.is_file():
        return {}
    kwargs = json.loads(sidecar.read_text())
    if not isinstance(kwargs, dict):
        raise ValueError(f"{sidecar} must hold a JSON object, got {type(kwargs).__name__}")
    return {k: tuple(v) if isinstance(v, list) else v for k, v in kwargs.items()}


def read_model_meta(model_path: str | Path) -> dict[str, Any] | None:
    """``model.json`` beside a model (algo, ``env_id`` it was trained on, interface, seed), or
    None without one (a model not saved by :mod:`pih_gym.training`) or when it is no JSON
    object."""
    path = Path(model_path).parent / MODEL_META_FILE
    try:
        meta = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    return meta if isinstance(meta, dict) else None


def load_model(path: str | Path, algo: type | None = None) -> Any:
    """The SB3 model at ``path`` on the CPU: of class ``algo`` (e.g.
    :func:`pih_gym.training.config.algo_class` of its ``model.json``), or, without it, PPO and
    else SAC (``ValueError`` naming both failures when it is neither)."""
    if algo is not None:
        return algo.load(str(path), device="cpu")
    from stable_baselines3 import PPO, SAC

    errors = []
    for cls in (PPO, SAC):
        try:
            return cls.load(str(path), device="cpu")
        except Exception as exc:  # the other loader may succeed
            errors.append(f"{cls.__name__}: {type(exc).__name__}: {exc}")
    raise ValueError(f"{str(path)!r} is neither a PPO nor a SAC model ({'; '.join(errors)})")


def load_vecnormalize(model_path: str | Path) -> Any | None:
    """``vecnormalize.pkl`` beside a model, frozen for use (``training=False``: statistics not
    updated; ``norm_reward=False``: raw rewards), or None without one."""
    stats = Path(model_path).parent / VECNORMALIZE_FILE
    if not stats.is_file():
        return None
    with stats.open("rb") as handle:
        vecnormalize = pickle.load(handle)  # the user's own training output
    vecnormalize.training = False
    vecnormalize.norm_reward = False
    return vecnormalize
