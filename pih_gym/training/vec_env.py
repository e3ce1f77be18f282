"""Stable-Baselines3 ``VecEnv`` adapter of the batched vector env.

:class:`BatchedPegInHoleVecEnv` wraps a :class:`~pih_gym.envs.vector.BatchedPegInHole`
(N envs stepped in lock-step on one batched loop) as SB3's ``VecEnv``: same-step autoreset,
``terminal_observation`` and ``TimeLimit.truncated`` in the per-env info dicts, so it can be
passed to ``PPO(..., env=BatchedPegInHoleVecEnv(8))``. It lives here, not in
:mod:`pih_gym.envs`, so that the env package imports no learner.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env import VecEnv
from stable_baselines3.common.vec_env.base_vec_env import VecEnvIndices

from pih_gym.envs.config import PegInHoleConfig
from pih_gym.envs.peg_in_hole import PegInHoleEnv
from pih_gym.envs.vector import BatchedPegInHole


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

    def _observation_buffer(self) -> np.ndarray:
        return np.zeros((self.num_envs, *self.observation_space.shape),
                        self.observation_space.dtype)

    def reset(self) -> np.ndarray:
        obs = self._observation_buffer()
        for i in range(self.num_envs):
            options = self._options[i] or None
            obs[i], self.reset_infos[i] = self.venv.reset_env(i, seed=self._seeds[i],
                                                              options=options)
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions, dtype=np.float32).reshape(self.venv.action_space.shape)

    def step_wait(self):
        if self._actions is None:
            raise RuntimeError("step_async() must be called before step_wait()")
        results = self.venv.step_envs(self._actions)
        self._actions = None
        obs = self._observation_buffer()
        rewards = np.zeros(self.num_envs, dtype=np.float32)
        dones = np.zeros(self.num_envs, dtype=bool)
        infos: list[dict[str, Any]] = []
        for i in range(self.num_envs):
            obs[i], rewards[i], terminated, truncated, info = results[i]
            dones[i] = terminated or truncated
            info["TimeLimit.truncated"] = bool(truncated and not terminated)
            if dones[i]:
                info["terminal_observation"] = obs[i].copy()
                obs[i], self.reset_infos[i] = self.venv.reset_env(i)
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
