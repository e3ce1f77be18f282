"""Gymnasium envs: :class:`PegInHoleEnv` (``pih_gym/PegInHole-v0``) and the batched vector env
:class:`BatchedPegInHole` (imported on first use). Its Stable-Baselines3 adapter is
:class:`pih_gym.training.vec_env.BatchedPegInHoleVecEnv`: this package imports no learner."""

from __future__ import annotations

from typing import Any

__all__ = ["BatchedPegInHole", "PegInHoleEnv"]


def __getattr__(name: str) -> Any:
    if name == "PegInHoleEnv":
        from pih_gym.envs.peg_in_hole import PegInHoleEnv

        return PegInHoleEnv
    if name == "BatchedPegInHole":
        from pih_gym.envs.vector import BatchedPegInHole

        return BatchedPegInHole
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
