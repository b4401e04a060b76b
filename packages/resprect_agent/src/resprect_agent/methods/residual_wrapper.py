"""The env seen by residual agents: observations carry the base action, actions are residuals."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from resprect_agent.errors import EnvSetupError
from resprect_agent.methods.base_policy import BasePolicy

BASE_KEY = "pretrained_output"


class ResidualActionWrapper(gym.Wrapper):
    """Adds ``pretrained_output`` (the base action) to the obs; executes clip(base + residual).

    Residuals lie within ``scale`` of the half range of each action entry (``action_space``);
    the total action is clipped to the env's own range (``total_space``).
    """

    def __init__(self, env: gym.Env, base: BasePolicy, scale: float = 1.0) -> None:
        super().__init__(env)
        space = env.observation_space
        if not isinstance(space, gym.spaces.Dict) or not isinstance(
            env.action_space, gym.spaces.Box
        ):
            raise EnvSetupError("residual methods need a Dict observation and a Box action space")
        if BASE_KEY in space.spaces:
            raise EnvSetupError(f"the env already has an observation key {BASE_KEY!r}")
        act = self.total_space = env.action_space
        self.observation_space = gym.spaces.Dict(
            {**space.spaces, BASE_KEY: gym.spaces.Box(act.low, act.high, act.shape, np.float32)}
        )
        bound = (scale * (act.high - act.low) / 2).astype(np.float32)
        self.action_space = gym.spaces.Box(-bound, bound, act.shape, np.float32)
        self.base = base
        self._base_action = np.zeros(act.shape, np.float32)

    def _with_base(self, obs: dict[str, Any]) -> dict[str, Any]:
        """Compute the base action for ``obs`` and attach it."""
        self._base_action = self.base(obs).astype(np.float32)
        return {**obs, BASE_KEY: self._base_action}

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        return self._with_base(obs), info

    def step(self, action: np.ndarray):
        total = np.clip(self._base_action + action, self.total_space.low, self.total_space.high)
        obs, reward, terminated, truncated, info = self.env.step(total)
        return self._with_base(obs), reward, terminated, truncated, {**info, "total_action": total}
