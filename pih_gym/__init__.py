"""pih_gym: peg-in-hole with a non-diagonal (triangular) admittance stiffness.

Importing the package registers the Gymnasium environments (:mod:`pih_gym.envs.registry`):

* ``pih_gym/PegInHole-v2`` — 20 mm peg, 40 µm clearance (the paper's tight case), on machined
  parts, under the readings of the paper's experiment (``docs/fidelity/readings.md``): a search
  press fitted on this peg, an insertion phase after the drop-in, the design's δ_set = 5√2 mm;
* ``pih_gym/PegInHole30-v2`` — 30 mm peg, 420 µm clearance, the same parts and readings;
* ``pih_gym/PegInHole-v1``, ``pih_gym/PegInHole30-v1`` — the two pegs on machined parts (a turned
  face on a ground plate with a rough-surface contact, 0.2 mm edge breaks, a lathe-faced dish
  and a misalignment drawn per episode, ``docs/fidelity/parts.md``) under one press and no
  insertion phase, kept bit for bit;
* ``pih_gym/PegInHole-v0``, ``pih_gym/PegInHole30-v0`` — the same pegs on the idealised parts
  (a flat face on one ring of pads, perfectly parallel, sharp edges) of every figure and model
  made before v1, kept bit for bit.

Every field of :class:`pih_gym.envs.config.PegInHoleConfig` and of its nested configs can be
overridden with ``gymnasium.make(id, **kwargs)`` (:meth:`PegInHoleConfig.with_overrides`): by its
flat name when no other field shares it (``friction=0.2``, ``filter_cutoff_hz=15.0``), always
by its qualified dotted name (``**{"sensor.force_noise_std_n": 0.3}``, on the command line
``--env-kwargs controller.joint.filter_cutoff_hz=15``), or as a section dict
(``scene={"friction": 0.2}``); ``action_mode`` and ``reward_<term>`` are aliases. A shared flat
name (``force_noise_std_n``, ``mode``) or a typo is refused with the spellings to use.
``peg_diameter_m=0.03`` is the paper's 30 mm peg with its 420 µm clearance (an override of the
peg without ``clearance_m`` takes the paper's clearance of that peg).
The episode lasts the config's ``max_episode_s`` (``gymnasium.make(id, max_episode_s=60)``
runs 60 s; no ``max_episode_steps`` needed).
Without importing the package first, use ``gymnasium.make("pih_gym:pih_gym/PegInHole-v2")``.
"""

from __future__ import annotations

import logging

from pih_gym.envs.registry import ENV_IDS, register_envs

# A library's loggers stay silent until the application configures logging (the command line
# does: pih_gym.cli.configure_logging).
logging.getLogger("pih_gym").addHandler(logging.NullHandler())

__version__ = "0.2.0"
__all__ = ["ENV_IDS", "register_envs"]

register_envs()
