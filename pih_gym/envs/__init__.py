"""Gymnasium envs: :class:`PegInHoleEnv` (``pih_gym/PegInHole-v0``), the batched vector env
:class:`BatchedPegInHole` and its Stable-Baselines3 adapter :class:`BatchedPegInHoleVecEnv`
(imported on first use: the adapter pulls in Stable-Baselines3 and torch)."""

from __future__ import annotations

from typing import Any

__all__ = ["BatchedPegInHole", "BatchedPegInHoleVecEnv", "PegInHoleEnv"]


def __getattr__(name: str) -> Any:
    if name == "PegInHoleEnv":
        from pih_gym.envs.peg_in_hole import PegInHoleEnv

        return PegInHoleEnv
    if name in ("BatchedPegInHole", "BatchedPegInHoleVecEnv"):
        from pih_gym.envs import vector

        return getattr(vector, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
