"""pih_gym: peg-in-hole with a non-diagonal (triangular) admittance stiffness.

Importing the package registers the Gymnasium environments (:mod:`pih_gym.envs.registry`):

* ``pih_gym/PegInHole-v0`` — 20 mm peg, 40 µm clearance (the paper's tight case);
* ``pih_gym/PegInHole30-v0`` — 30 mm peg, 420 µm clearance.

Every field of :class:`pih_gym.envs.config.PegInHoleConfig` (and of its nested configs) can be
overridden with ``gymnasium.make(id, **kwargs)``, e.g. ``friction=0.2``, ``action_mode="paper"``.
The episode lasts the config's ``max_episode_s`` (``gymnasium.make(id, max_episode_s=60)``
runs 60 s; no ``max_episode_steps`` needed).
Without importing the package first, use ``gymnasium.make("pih_gym:pih_gym/PegInHole-v0")``.
"""

from __future__ import annotations

from pih_gym.envs.registry import ENV_IDS, register_envs

__version__ = "0.1.0"
__all__ = ["ENV_IDS", "register_envs"]

register_envs()
