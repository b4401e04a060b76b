"""Replay buffer of flat transitions on preallocated torch tensors."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import torch


class Batch(NamedTuple):
    """A sampled minibatch; ``terminated`` excludes truncation so truncated steps bootstrap."""

    obs: torch.Tensor
    actions: torch.Tensor
    rewards: torch.Tensor
    next_obs: torch.Tensor
    terminated: torch.Tensor


class ReplayBuffer:
    """Ring buffer of (obs, action, reward, next_obs, terminated) with uniform sampling.

    One row of a single (capacity, width) tensor per transition, the named fields being column
    views of it, so that sampling a minibatch is one row gather instead of one per field.
    """

    def __init__(self, capacity: int, obs_dim: int, act_dim: int, device: torch.device) -> None:
        self.capacity, self.device = capacity, device
        self._rows = torch.zeros(capacity, 2 * obs_dim + act_dim + 2, device=device)
        self.obs, self.actions, self.rewards, self.next_obs, self.terminated = self._fields(
            self._rows, obs_dim, act_dim
        )
        self.obs_dim, self.act_dim = obs_dim, act_dim
        self.pos, self.size = 0, 0

    @staticmethod
    def _fields(rows: torch.Tensor, obs_dim: int, act_dim: int) -> Batch:
        """Column views (obs, next_obs, actions, rewards, terminated) of a block of rows."""
        obs, next_obs, actions, rewards, terminated = rows.split(
            (obs_dim, obs_dim, act_dim, 1, 1), dim=1
        )
        return Batch(obs, actions, rewards.squeeze(1), next_obs, terminated.squeeze(1))

    def __len__(self) -> int:
        return self.size

    def add(
        self,
        obs: np.ndarray,
        action: np.ndarray,
        reward: float,
        next_obs: np.ndarray,
        terminated: bool,
    ) -> None:
        """Store one transition, overwriting the oldest when full."""
        i = self.pos
        self.obs[i] = torch.as_tensor(obs)
        self.actions[i] = torch.as_tensor(action)
        self.rewards[i] = float(reward)
        self.next_obs[i] = torch.as_tensor(next_obs)
        self.terminated[i] = float(terminated)
        self.pos = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def sample(self, batch_size: int) -> Batch:
        """A uniform minibatch (with replacement) drawn with torch's global RNG."""
        idx = torch.randint(0, self.size, (batch_size,), device=self.device)
        return self._fields(self._rows.index_select(0, idx), self.obs_dim, self.act_dim)

    def state_dict(self) -> dict:
        """The filled part of the buffer and its write position."""
        n = self.size
        return {
            "pos": self.pos,
            "size": n,
            "obs": self.obs[:n].cpu().clone(),
            "actions": self.actions[:n].cpu().clone(),
            "rewards": self.rewards[:n].cpu().clone(),
            "next_obs": self.next_obs[:n].cpu().clone(),
            "terminated": self.terminated[:n].cpu().clone(),
        }

    def load_state_dict(self, state: dict) -> None:
        """Restore what ``state_dict`` returned."""
        n = state["size"]
        for name in ("obs", "actions", "rewards", "next_obs", "terminated"):
            getattr(self, name)[:n] = state[name].to(self.device)
        self.pos, self.size = state["pos"], n
