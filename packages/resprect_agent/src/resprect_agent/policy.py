"""A training checkpoint as a policy for your own code, with the env it acts in.

from resprect_agent import TrainedPolicy

policy = TrainedPolicy.load("runs/resprect-mustard_bottle-0/checkpoints/last.pt")
env = policy.make_env()  # residual methods: the env adds the base action, as in training
obs, info = env.reset(seed=0)
obs, reward, terminated, truncated, info = env.step(policy(obs))
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch

from resprect_agent.bases import base_path
from resprect_agent.config import Config, from_dict
from resprect_agent.core.checkpoint import Checkpoint
from resprect_agent.core.flatten import ObsFlattener
from resprect_agent.core.sac import resolve_device
from resprect_agent.env_factory import EnvSpec, make_env
from resprect_agent.methods import Context, get_method
from resprect_agent.methods.base_policy import BasePolicy, check_spaces


class TrainedPolicy:
    """The actor of a checkpoint written by ``python -m resprect_agent.train``."""

    def __init__(self, checkpoint: Checkpoint, path: Path, device: torch.device) -> None:
        self.path, self.device = path, device
        self.method: str = checkpoint.method
        self.config: Config = from_dict(checkpoint.config, str(path))
        self.env_spec = EnvSpec(**checkpoint.env_spec)
        self._base = checkpoint.base
        self._actor = BasePolicy(checkpoint, device)

    @classmethod
    def load(cls, path: str | Path, device: str = "cpu") -> TrainedPolicy:
        """Read a checkpoint (a file, a run folder or a shipped base's name: ``"procedural"``);
        a missing or corrupt file raises a one-line ``CheckpointError``."""
        path = base_path(path)
        return cls(Checkpoint.load(path), path, resolve_device(device))

    def make_env(self, obj: str | None = None, max_episode_steps: int | None = None) -> gym.Env:
        """A new env as the policy was trained in: same id, features and wrapping.

        ``obj`` (default: the training object) and ``max_episode_steps`` change the task; the
        env's spaces are checked against the checkpoint's.
        """
        spec = dataclasses.replace(
            self.env_spec,
            obj=obj or self.env_spec.obj,
            max_episode_steps=max_episode_steps or self.env_spec.max_episode_steps,
        )
        method = get_method(self.method)
        ctx = Context(self.config, self.device, 0, lambda o: make_env(spec, o), self._base)
        env = method.wrap_env(make_env(spec, None, str(self.device)), ctx)
        flatten = ObsFlattener(env.observation_space)
        check_spaces(
            self._actor.record.spaces, flatten, env.action_space, f"checkpoint {self.path}"
        )
        return env

    def __call__(self, obs: Any) -> np.ndarray:
        """The deterministic action (the squashed mean) for one observation of ``make_env()``."""
        return self._actor(obs)

    def sample(self, obs: Any) -> np.ndarray:
        """An action drawn from the policy's squashed Gaussian (draws from torch's generator)."""
        return self._actor.act(obs, deterministic=False)
