"""A batched vector env: N peg-in-hole envs stepped in lock-step on one batched loop.

:class:`BatchedPegInHole` is a ``gymnasium.vector.VectorEnv`` of ``num_envs``
:class:`~pih_gym.envs.peg_in_hole.PegInHoleEnv` instances built on the rows of one
:class:`~pih_gym.loop.BatchedLoop` (N plants and one batched controller): every control tick
is one compiled call for all N controllers (wrench transform, admittance, IK, joint control,
their kinematics), then the N MuJoCo plants, each stepped as the single env steps it.
Observation, reward, termination and info code is the single env's own: per agent step, each
env's :meth:`~PegInHoleEnv.apply_action`, the loop's ticks of all rows
(:meth:`~pih_gym.loop.BatchedLoop.run`), each env's :meth:`~PegInHoleEnv.finish_step`; and the
per-env arithmetic of the batched tick is the same compiled code whatever N, so env ``i`` of a
batch reset with seed ``s + i`` produces **bit for bit** the observations, rewards,
terminations and info of a lone ``PegInHoleEnv`` reset with ``s + i``
(``tests/test_vector_env.py``).

Autoreset: gymnasium's default ``NEXT_STEP`` — the step after an env terminates or truncates
resets it (its action is ignored) and returns the reset observation, reward 0, no termination,
and the reset info. ``info`` is gymnasium's vector dict (``info[key][i]`` and the mask
``info["_" + key]``), with the single env's keys; ``insertion_time_s`` (None until success) is
an object array.

:class:`pih_gym.training.vec_env.BatchedPegInHoleVecEnv` adapts it to Stable-Baselines3's
``VecEnv`` (this package imports no learner).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from pih_gym.envs.config import PegInHoleConfig
from pih_gym.envs.peg_in_hole import PegInHoleEnv
from pih_gym.loop import BatchedLoop

#: Info keys whose value may be None (kept in object arrays).
_OPTIONAL_INFO = ("insertion_time_s", "drop_in_time_s")


class BatchedPegInHole(gym.vector.VectorEnv):
    """``num_envs`` peg-in-hole envs on one batched loop (see the module docstring).

    Args:
        num_envs: number of envs, an integer >= 1.
        config: a :class:`PegInHoleConfig` shared by all envs; or None and flat keyword
            overrides as for :class:`PegInHoleEnv` (``peg_diameter_m=0.03``, ...). An unknown
            name raises ``ValueError`` naming it.
        render_mode: ``"rgb_array"`` or ``"depth_array"``: :meth:`render` returns one image
            per env (a tuple, as Gymnasium's vector envs); ``width``, ``height`` and
            ``camera_name`` as for :class:`PegInHoleEnv`. (No ``"human"``: N viewers.)
    """

    metadata: ClassVar[dict[str, Any]] = {"autoreset_mode": AutoresetMode.NEXT_STEP,
                                          "render_modes": ["rgb_array", "depth_array"]}

    def __init__(self, num_envs: int, config: PegInHoleConfig | None = None, *,
                 render_mode: str | None = None,
                 width: int = PegInHoleEnv.DEFAULT_RENDER_WIDTH,
                 height: int = PegInHoleEnv.DEFAULT_RENDER_HEIGHT,
                 camera_name: str = PegInHoleEnv.DEFAULT_CAMERA,
                 **env_kwargs: Any) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode of a vector env must be one of "
                             f"{self.metadata['render_modes']}, got {render_mode!r}")
        if isinstance(num_envs, bool) or not isinstance(num_envs, int | np.integer) \
                or num_envs < 1:
            raise ValueError(f"num_envs must be an integer >= 1, got {num_envs!r}")
        self.num_envs = n = int(num_envs)
        self.config = cfg = PegInHoleEnv.resolve_config(config, **env_kwargs)
        #: The loop the envs run on: env ``i`` is built on its row ``i``.
        self.loop = BatchedLoop.build(n, cfg.scene, cfg.controller, cfg.sensor,
                                      stiffness=cfg.action.to_stiffness(np.zeros(cfg.action.size)))
        self.envs = [PegInHoleEnv(cfg, loop=row, render_mode=render_mode, width=width,
                                  height=height, camera_name=camera_name)
                     for row in self.loop.rows]
        first = self.envs[0]
        self.single_observation_space = first.observation_space
        self.single_action_space = first.action_space
        self.observation_space = batch_space(first.observation_space, n)
        self.action_space = batch_space(first.action_space, n)
        self.metadata = {**self.metadata, "render_fps": first.metadata["render_fps"]}
        self.render_mode = render_mode
        self._observations = np.zeros((n, *first.observation_space.shape), np.float32)
        self._rewards = np.zeros(n)
        self._terminations = np.zeros(n, dtype=bool)
        self._truncations = np.zeros(n, dtype=bool)
        self._autoreset = np.zeros(n, dtype=bool)
        self._started = False

    @property
    def dt(self) -> float:
        """Agent period [s]."""
        return self.config.agent_period_s

    # ------------------------------------------------------------------ gymnasium API
    def reset(self, *, seed: int | Sequence[int | None] | None = None,
              options: dict[str, Any] | None = None):
        """Reset every env (or those of ``options["reset_mask"]``); ``seed`` an int gives env
        ``i`` the seed ``seed + i`` (as ``SyncVectorEnv``). Other options go to every env."""
        n = self.num_envs
        seeds = [None] * n if seed is None else \
            [seed + i for i in range(n)] if isinstance(seed, int | np.integer) else list(seed)
        if len(seeds) != n:
            raise ValueError(f"seed must be an int or {n} seeds, got {seed!r}")
        options = dict(options or {})
        mask = np.asarray(options.pop("reset_mask", np.ones(n, dtype=bool)))
        if mask.shape != (n,) or mask.dtype != np.bool_:
            raise ValueError(f"options['reset_mask'] must be {n} booleans, got {mask!r}")
        infos: dict[str, Any] = {}
        for i in np.flatnonzero(mask):
            _, info = self.reset_env(int(i), seed=seeds[i], options=options or None)
            infos = self._add_env_info(infos, info, i)
        self._started = True
        return self._observations.copy(), infos

    def reset_env(self, index: int, *, seed: int | None = None,
                  options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset env ``index`` alone (its next :meth:`step` steps it); returns its observation
        (a copy) and info."""
        self._observations[index], info = self.envs[index].reset(seed=seed, options=options)
        self._autoreset[index] = False
        self._started = True
        return self._observations[index].copy(), info

    def step(self, actions: np.ndarray):
        """One agent step of every env (next-step autoreset); see the module docstring."""
        if not self._started:
            raise RuntimeError("call reset() before step()")
        resetting = self._autoreset.copy()
        infos: dict[str, Any] = {}
        results = self.step_envs(actions, ~resetting)
        for i in range(self.num_envs):
            if resetting[i]:
                self._observations[i], info = self.envs[i].reset()
                self._rewards[i] = 0.0
                self._terminations[i] = self._truncations[i] = False
            else:
                (self._observations[i], self._rewards[i], self._terminations[i],
                 self._truncations[i], info) = results[i]
            infos = self._add_env_info(infos, info, i)
        self._autoreset = self._terminations | self._truncations
        return (self._observations.copy(), self._rewards.copy(), self._terminations.copy(),
                self._truncations.copy(), infos)

    def render(self) -> tuple[np.ndarray, ...] | None:
        """One image per env (its :meth:`PegInHoleEnv.render`), or None without a render
        mode."""
        if self.render_mode is None:
            gym.logger.warn("render() was called but the vector env has no render_mode: make it "
                            'with gym.make_vec(env_id, n, render_mode="rgb_array")')
            return None
        return tuple(env.render() for env in self.envs)

    def close_extras(self, **kwargs: Any) -> None:
        for env in self.envs:
            env.close()

    def step_envs(self, actions: np.ndarray, stepping: np.ndarray | None = None
                  ) -> dict[int, tuple]:
        """One agent step of the envs with ``stepping[i]`` (default all), no autoreset: each
        one's ``step`` result by index (``actions`` (num_envs, action size); the others' rows
        are ignored)."""
        actions = np.asarray(actions)
        if actions.shape != self.action_space.shape:
            raise ValueError(f"actions must have shape {self.action_space.shape}, got "
                             f"{actions.shape}")
        if stepping is None:
            stepping = np.ones(self.num_envs, dtype=bool)
        index = np.flatnonzero(stepping)
        for i in index:
            if self.envs[i].approach is None:
                raise RuntimeError(f"env {i} was not reset")
            self.envs[i].apply_action(actions[i])
        stats = self.loop.run(self.config.control_steps_per_action, stepping)
        return {int(i): self.envs[i].finish_step(stats) for i in index}

    # ------------------------------------------------------------------ internals
    def _add_env_info(self, infos: dict[str, Any], info: dict[str, Any], i: int):
        for key in _OPTIONAL_INFO:
            if key in info and key not in infos:
                infos[key] = np.full(self.num_envs, None, dtype=object)
        return self._add_info(infos, info, int(i))
