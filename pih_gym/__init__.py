"""pih_gym: peg-in-hole with a non-diagonal (triangular) admittance stiffness.

Importing the package registers the Gymnasium environments:

* ``pih_gym/PegInHole-v0`` — 20 mm peg, 40 µm clearance (the paper's tight case);
* ``pih_gym/PegInHole30-v0`` — 30 mm peg, 420 µm clearance.

Every field of :class:`pih_gym.envs.config.PegInHoleConfig` (and of its nested configs) can be
overridden with ``gymnasium.make(id, **kwargs)``, e.g. ``friction=0.2``, ``action_mode="paper"``.
Without importing the package first, use ``gymnasium.make("pih_gym:pih_gym/PegInHole-v0")``.
"""

from __future__ import annotations

__version__ = "0.1.0"

ENV_IDS = ("pih_gym/PegInHole-v0", "pih_gym/PegInHole30-v0")


def register_envs() -> None:
    """Register the environments with Gymnasium (idempotent)."""
    import gymnasium as gym

    from pih_gym.envs.config import PegInHoleConfig

    steps = PegInHoleConfig().max_episode_steps
    variants = {
        "pih_gym/PegInHole-v0": {},
        "pih_gym/PegInHole30-v0": {"peg_diameter_m": 0.030, "clearance_m": 420e-6},
    }
    for env_id, kwargs in variants.items():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point="pih_gym.envs.peg_in_hole:PegInHoleEnv",
                         max_episode_steps=steps, kwargs=kwargs)


register_envs()
