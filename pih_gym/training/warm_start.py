"""Start a new policy's mean action at a baseline design's constant action.

The hyperparameter ``initial_mean: analytic`` (any name of :data:`pih_gym.policies.BASELINES`
the env's action mode can express) makes a new model's policy act, before its first update, as
the design does, for every observation: the action layer's weights are zeroed and its bias is
set to the design's action. The action space is unchanged (the env's own ``offdiag`` mode, say);
only where the search starts moves. Exploration then perturbs the design instead of the zero K,
which fails less often in ``offdiag`` (``docs/learned/offdiag_budget/``).

- PPO (a Gaussian clipped to [-1, 1]): ``action_net``'s bias is the action itself.
- SAC (a tanh-squashed Gaussian): ``actor.mu``'s bias is ``atanh(action)``, the entries clipped
  to ±(1 − 1e-6) first so the bias stays finite.

The layer's weights learn from the first update on (their gradient is the latent features times
the mean's gradient); the layers below them start learning one update later. A resumed run keeps
its checkpoint's weights: the key only acts on a new model.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

INITIAL_MEAN_KEY = "initial_mean"
"""The hyperparameter that names the design the policy's mean starts at (``null``: SB3's own
initialisation)."""
_SQUASH_MARGIN = 1e-6


def design_action(design: str, env_id: str, env_kwargs: Mapping[str, Any]) -> np.ndarray:
    """The constant action of the baseline ``design`` in the env's action mode, in [-1, 1].

    Raises ``ValueError`` naming the design if it is unknown or the mode cannot express it.
    """
    from pih_gym.envs.registry import env_config
    from pih_gym.policies import baseline_policy

    if not isinstance(design, str):
        raise ValueError(f"{INITIAL_MEAN_KEY} must be a baseline name such as 'analytic' or "
                         f"null, got {design!r}")
    try:
        policy = baseline_policy(design, env_config(env_id, dict(env_kwargs)))
    except ValueError as exc:
        raise ValueError(f"{INITIAL_MEAN_KEY}={design!r}: {exc}") from exc
    return np.asarray(policy.action, dtype=np.float64)


def _linear(module: Any) -> Any:
    """The ``torch.nn.Linear`` of an action layer (SAC wraps it with a Hardtanh under gSDE)."""
    import torch.nn as nn

    if isinstance(module, nn.Linear):
        return module
    if isinstance(module, nn.Sequential) and isinstance(module[0], nn.Linear):
        return module[0]
    raise TypeError(f"the action layer is {type(module).__name__}, not a Linear layer")


def set_initial_mean(model: Any, action: np.ndarray) -> None:
    """Make ``model``'s policy mean equal ``action`` for every observation (see the module)."""
    import torch
    from stable_baselines3 import PPO, SAC

    action = np.asarray(action, dtype=np.float64).reshape(-1)
    if isinstance(model, PPO):
        layer, bias = _linear(model.policy.action_net), action
    elif isinstance(model, SAC):
        layer = _linear(model.policy.actor.mu)
        bias = np.arctanh(np.clip(action, -1.0 + _SQUASH_MARGIN, 1.0 - _SQUASH_MARGIN))
    else:
        raise TypeError(f"{INITIAL_MEAN_KEY} supports PPO and SAC, not {type(model).__name__}")
    if layer.out_features != action.size:
        raise ValueError(f"{INITIAL_MEAN_KEY}: the design's action has {action.size} entries, "
                         f"the policy's {layer.out_features}")
    with torch.no_grad():
        layer.weight.zero_()
        layer.bias.copy_(torch.as_tensor(bias, dtype=layer.bias.dtype))
