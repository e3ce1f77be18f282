"""A batched vector env: N peg-in-hole envs stepped in lock-step with one batched controller.

:class:`BatchedPegInHole` is a ``gymnasium.vector.VectorEnv`` of ``num_envs``
:class:`~pih_gym.envs.peg_in_hole.PegInHoleEnv` instances whose controllers are the rows of one
:class:`~pih_gym.control.controller.BatchedAdmittanceController`: every control tick is one
compiled call for all N controllers (wrench transform, admittance, IK, joint control, their
kinematics), then the N MuJoCo plants, each stepped as the single env steps it. Observation,
reward, termination and info code is the single env's own
(:meth:`PegInHoleEnv._begin_step`, :func:`~pih_gym.envs.peg_in_hole.run_agent_ticks`,
:meth:`PegInHoleEnv._end_step`), and the per-env arithmetic of the batched tick is the same
compiled code whatever N, so env ``i`` of a batch reset with seed ``s + i`` produces **bit for
bit** the observations, rewards, terminations and info of a lone ``PegInHoleEnv`` reset with
``s + i`` (``tests/test_vector_env.py``).

Autoreset: gymnasium's default ``NEXT_STEP`` — the step after an env terminates or truncates
resets it (its action is ignored) and returns the reset observation, reward 0, no termination,
and the reset info. ``info`` is gymnasium's vector dict (``info[key][i]`` and the mask
``info["_" + key]``), with the single env's keys; ``insertion_time_s`` (None until success) is
an object array.

:class:`BatchedPegInHoleVecEnv` adapts it to Stable-Baselines3's ``VecEnv`` (same-step
autoreset, ``terminal_observation`` and ``TimeLimit.truncated`` in the per-env info dicts), so
it can be passed to ``PPO(..., env=BatchedPegInHoleVecEnv(8))``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space
from stable_baselines3.common.vec_env import VecEnv
from stable_baselines3.common.vec_env.base_vec_env import VecEnvIndices

from pih_gym.control.controller import BatchedAdmittanceController
from pih_gym.envs.config import PegInHoleConfig
from pih_gym.envs.peg_in_hole import PegInHoleEnv, run_agent_ticks
from pih_gym.sim.batch import PlantBatch
from pih_gym.sim.plant import Plant

#: Info keys whose value may be None (kept in object arrays).
_OPTIONAL_INFO = ("insertion_time_s",)


class BatchedPegInHole(gym.vector.VectorEnv):
    """``num_envs`` peg-in-hole envs with one batched controller (see the module docstring).

    Args:
        num_envs: number of envs, an integer >= 1.
        config: a :class:`PegInHoleConfig` shared by all envs; or None and flat keyword
            overrides as for :class:`PegInHoleEnv` (``peg_diameter_m=0.03``, ...). An unknown
            name raises ``ValueError`` naming it.
    """

    metadata: ClassVar[dict[str, Any]] = {"autoreset_mode": AutoresetMode.NEXT_STEP,
                                          "render_modes": []}

    def __init__(self, num_envs: int, config: PegInHoleConfig | None = None,
                 **env_kwargs: Any) -> None:
        if isinstance(num_envs, bool) or not isinstance(num_envs, int | np.integer) \
                or num_envs < 1:
            raise ValueError(f"num_envs must be an integer >= 1, got {num_envs!r}")
        self.num_envs = n = int(num_envs)
        first = PegInHoleEnv(config, **env_kwargs)
        self.config = cfg = first.config
        self.envs = [first] + [PegInHoleEnv(cfg) for _ in range(n - 1)]
        self.batch = BatchedAdmittanceController(
            n, cfg.controller, Plant.robot_description(first.loop.scene),
            cfg.action.to_stiffness(np.zeros(cfg.action.size)))
        for env, controller in zip(self.envs, self.batch.controllers, strict=True):
            env.loop.controller = controller  # the env's controller becomes a row of the batch
            env.loop.reset()
        self.single_observation_space = first.observation_space
        self.single_action_space = first.action_space
        self.observation_space = batch_space(first.observation_space, n)
        self.action_space = batch_space(first.action_space, n)
        self.metadata = {**self.metadata, "render_fps": first.metadata["render_fps"]}
        self.render_mode = None
        self._observations = np.zeros((n, *first.observation_space.shape), np.float32)
        self._rewards = np.zeros(n)
        self._terminations = np.zeros(n, dtype=bool)
        self._truncations = np.zeros(n, dtype=bool)
        self._autoreset = np.zeros(n, dtype=bool)
        self._plants = PlantBatch()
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
            self._observations[i], info = self.envs[i].reset(seed=seeds[i],
                                                             options=options or None)
            infos = self._add_env_info(infos, info, i)
            self._autoreset[i] = False
        self._started = True
        return self._observations.copy(), infos

    def step(self, actions: np.ndarray):
        """One agent step of every env (next-step autoreset); see the module docstring."""
        if not self._started:
            raise RuntimeError("call reset() before step()")
        resetting = self._autoreset.copy()
        infos: dict[str, Any] = {}
        results = self._step_envs(actions, ~resetting)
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

    def close_extras(self, **kwargs: Any) -> None:
        for env in self.envs:
            env.close()

    # ------------------------------------------------------------------ internals
    def _step_envs(self, actions: np.ndarray, stepping: np.ndarray) -> dict[int, tuple]:
        """Agent step of the envs with ``stepping[i]``: their results by index."""
        actions = np.asarray(actions)
        if actions.shape != self.action_space.shape:
            raise ValueError(f"actions must have shape {self.action_space.shape}, got "
                             f"{actions.shape}")
        index = np.flatnonzero(stepping)
        for i in index:
            if self.envs[i]._approach is None:
                raise RuntimeError(f"env {i} was not reset")
            self.envs[i]._begin_step(actions[i])
        stats = run_agent_ticks(self.envs, self.batch, self._plants, stepping)
        return {int(i): self.envs[i]._end_step(float(stats.peak_force[i]),
                                               float(stats.mean_force[i]),
                                               bool(stats.diverged[i])) for i in index}

    def _add_env_info(self, infos: dict[str, Any], info: dict[str, Any], i: int):
        for key in _OPTIONAL_INFO:
            if key in info and key not in infos:
                infos[key] = np.full(self.num_envs, None, dtype=object)
        return self._add_info(infos, info, int(i))


class BatchedPegInHoleVecEnv(VecEnv):
    """Stable-Baselines3 ``VecEnv`` over a :class:`BatchedPegInHole` (same-step autoreset:
    a done env is reset at once, its last observation in ``info["terminal_observation"]``).

    Args:
        num_envs: number of envs (>= 1); the other arguments build the
            :class:`BatchedPegInHole`.
    """

    def __init__(self, num_envs: int, config: PegInHoleConfig | None = None,
                 **env_kwargs: Any) -> None:
        self.venv = BatchedPegInHole(num_envs, config, **env_kwargs)
        super().__init__(self.venv.num_envs, self.venv.single_observation_space,
                         self.venv.single_action_space)
        self._actions: np.ndarray | None = None

    @property
    def envs(self) -> list[PegInHoleEnv]:
        return self.venv.envs

    def reset(self) -> np.ndarray:
        obs = np.zeros_like(self.venv._observations)
        for i, env in enumerate(self.envs):
            options = self._options[i] or None
            obs[i], self.reset_infos[i] = env.reset(seed=self._seeds[i], options=options)
        self.venv._started = True
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions, dtype=np.float32).reshape(self.venv.action_space.shape)

    def step_wait(self):
        if self._actions is None:
            raise RuntimeError("step_async() must be called before step_wait()")
        results = self.venv._step_envs(self._actions, np.ones(self.num_envs, dtype=bool))
        self._actions = None
        obs = np.zeros_like(self.venv._observations)
        rewards = np.zeros(self.num_envs, dtype=np.float32)
        dones = np.zeros(self.num_envs, dtype=bool)
        infos: list[dict[str, Any]] = []
        for i in range(self.num_envs):
            obs[i], rewards[i], terminated, truncated, info = results[i]
            dones[i] = terminated or truncated
            info["TimeLimit.truncated"] = bool(truncated and not terminated)
            if dones[i]:
                info["terminal_observation"] = obs[i].copy()
                obs[i], self.reset_infos[i] = self.envs[i].reset()
            infos.append(info)
        return obs, rewards, dones, infos

    def close(self) -> None:
        self.venv.close()

    def _targets(self, indices: VecEnvIndices) -> list[PegInHoleEnv]:
        return [self.envs[i] for i in self._get_indices(indices)]

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        return [getattr(env, attr_name) for env in self._targets(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        for env in self._targets(indices):
            setattr(env, attr_name, value)

    def env_method(self, method_name: str, *method_args, indices: VecEnvIndices = None,
                   **method_kwargs) -> list[Any]:
        return [getattr(env, method_name)(*method_args, **method_kwargs)
                for env in self._targets(indices)]

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper],
                       indices: VecEnvIndices = None) -> list[bool]:
        return [isinstance(env, wrapper_class) for env in self._targets(indices)]

    def get_images(self) -> list[np.ndarray | None]:
        return [None for _ in self.envs]
