"""Start a new policy's mean action at a baseline design's constant action.

The hyperparameter ``initial_mean: analytic`` (any name of :data:`pih_gym.policies.BASELINES`
the env's action mode can express, with its parameters, e.g. ``analytic:delta_set_mm=6``)
makes a new model's policy act, before its first update, as the design does, for every
observation: the action layer's weights are zeroed and its bias is
set to the design's action. The action space is unchanged (the env's own ``offdiag`` mode, say);
only where the search starts moves. Exploration then perturbs the design instead of the zero K,
which fails less often in ``offdiag`` (``docs/learned/offdiag_budget/``).

- PPO (a Gaussian clipped to [-1, 1]): ``action_net``'s bias is the action itself.
- SAC (a tanh-squashed Gaussian): ``actor.mu``'s bias is ``atanh(action)``, the entries clipped
  to ±(1 − 1e-6) first so the bias stays finite.

``initial_log_std: -4`` (SAC with its default Gaussian, not gSDE) does the same to the layer
that gives SAC's log std: its weights zeroed, its bias the value, so the policy's std starts at
``exp(value)`` (pre-tanh) for every observation. SB3's SAC has no such setting (its
``log_std_init`` is gSDE's), and its default start, a std of ~0.6 per action, fails nearly every
``offdiag`` episode. Under gSDE the noise is ``exp(log_std)`` times the norm of the ReLU
features of the normalised observation, which is not bounded: with ``log_std_init`` −3 the
first actions strayed 0.2 (median) to 0.5 (p95) from the design, and 98 % of the episodes
failed (``docs/learned/offdiag_warm/``).

The layers' weights learn from the first update on (their gradient is the latent features times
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
ACTOR_WARMUP_KEY = "actor_warmup_steps"
"""The hyperparameter that keeps SAC's actor frozen for that many agent steps while its critics
learn (:class:`pih_gym.training.callbacks.ActorWarmupCallback`; 0 or null: none)."""
INITIAL_LOG_STD_KEY = "initial_log_std"
"""The hyperparameter that sets SAC's initial log std (``null``: SB3's own initialisation)."""
_SQUASH_MARGIN = 1e-6


def design_action(design: str, env_id: str, env_kwargs: Mapping[str, Any]) -> np.ndarray:
    """The constant action of the baseline ``design`` in the env's action mode, in [-1, 1].

    Raises ``ValueError`` naming the design if it is unknown or the mode cannot express it.
    """
    from pih_gym.envs.registry import env_config
    from pih_gym.policies import baseline_policy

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


def check_warm_start_keys(algo: str, hp: Mapping[str, Any], source: str) -> None:
    """Raise ``ValueError`` naming the key if ``hp`` cannot use one of the warm-start keys as
    given (whether the design fits the env's action mode is :func:`design_action`'s)."""
    initial = hp.get(INITIAL_MEAN_KEY)
    if initial is not None and not isinstance(initial, str):
        raise ValueError(f"{source}: {INITIAL_MEAN_KEY} must be a baseline name such as "
                         f"'analytic' or null, got {initial!r}")
    log_std = hp.get(INITIAL_LOG_STD_KEY)
    if log_std is not None:
        if isinstance(log_std, bool) or not isinstance(log_std, (int, float)) or \
                not np.isfinite(log_std):
            raise ValueError(f"{source}: {INITIAL_LOG_STD_KEY} must be a finite number (the "
                             f"log of the initial std), got {log_std!r}")
        if algo != "sac" or hp.get("use_sde", False):
            raise ValueError(f"{source}: {INITIAL_LOG_STD_KEY} is for SAC without gSDE (got "
                             f"algo {algo!r}, use_sde {hp.get('use_sde', False)!r}); PPO and "
                             f"gSDE set theirs with policy_kwargs.log_std_init")
    warmup = hp.get(ACTOR_WARMUP_KEY)
    if warmup is not None:
        if isinstance(warmup, bool) or not isinstance(warmup, int) or warmup < 0:
            raise ValueError(f"{source}: {ACTOR_WARMUP_KEY} must be an integer >= 0 (agent "
                             f"steps), got {warmup!r}")
        if algo != "sac":
            raise ValueError(f"{source}: {ACTOR_WARMUP_KEY} is for SAC (its critics learn while "
                             f"the actor waits), got algo {algo!r}")


def initialise(model: Any, action: np.ndarray | None, hp: Mapping[str, Any]) -> None:
    """Apply the warm start to a new model: its mean at ``action`` (None: SB3's own) and, with
    ``hp[initial_log_std]``, SAC's std."""
    if action is not None:
        set_initial_mean(model, action)
    if hp.get(INITIAL_LOG_STD_KEY) is not None:
        set_initial_log_std(model, hp[INITIAL_LOG_STD_KEY])


def set_initial_log_std(model: Any, value: float) -> None:
    """Make SAC's (non-gSDE) policy std ``exp(value)`` for every observation."""
    import torch

    layer = _linear(model.policy.actor.log_std)
    with torch.no_grad():
        layer.weight.zero_()
        layer.bias.fill_(float(value))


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
