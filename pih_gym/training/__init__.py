"""Training infrastructure for PPO and SAC (Stable-Baselines3) on ``pih_gym/PegInHole-v0``.

* :mod:`~pih_gym.training.config` — hyperparameters from YAML keyed by env id (the
  rl-baselines3-zoo layout, no ``eval``), CLI overrides, the run's :class:`TrainConfig`.
* :mod:`~pih_gym.training.envs` — picklable env factories, ``SubprocVecEnv`` workers with one
  torch thread, ``Monitor`` with ``is_success``, the held-out hole offsets of the evaluation.
* :mod:`~pih_gym.training.checkpoints` — atomic checkpoints (model, VecNormalize, replay
  buffer) and the published final model; the files are those of :mod:`pih_gym.artifacts`.
* :mod:`~pih_gym.training.callbacks` — the checkpoint, evaluation and best-model callbacks.
* :mod:`~pih_gym.training.run` — :func:`train`, :func:`resume`, :func:`load_trained`.

The command line is ``pih-gym train`` (:mod:`pih_gym.cli`); ``training/README.md`` describes a run
directory. Importing this package imports neither torch nor SB3; its modules do.
"""

from __future__ import annotations

from pih_gym.training.config import (
    EVAL_OFFSETS_M,
    TrainConfig,
    default_hyperparams_path,
    load_hyperparams,
    resolve_config,
)

__all__ = [
    "EVAL_OFFSETS_M", "TrainConfig", "default_hyperparams_path", "load_hyperparams",
    "load_trained", "resolve_config", "resume", "train",
]


def train(*args, **kwargs):
    """:func:`pih_gym.training.run.train` (imported on first use: it imports torch and SB3)."""
    from pih_gym.training.run import train as _train

    return _train(*args, **kwargs)


def resume(*args, **kwargs):
    """:func:`pih_gym.training.run.resume`."""
    from pih_gym.training.run import resume as _resume

    return _resume(*args, **kwargs)


def load_trained(*args, **kwargs):
    """:func:`pih_gym.training.run.load_trained`."""
    from pih_gym.training.run import load_trained as _load

    return _load(*args, **kwargs)
