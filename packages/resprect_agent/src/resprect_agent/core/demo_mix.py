"""Demonstrations kept apart from the online replay buffer, a fixed share of every minibatch.

Prefilled into one FIFO (the paper's G-PAYN), demonstrations are a shrinking fraction of each
batch and are dropped once the buffer wraps; kept in their own buffer and sampled as a fixed share
(the symmetric sampling of RLPD, Ball et al. 2023), they keep guiding the critics and, with a
behaviour-cloning term (``SAC.update``), the actor for the whole run.
"""

from __future__ import annotations

import numpy as np
import torch

from resprect_agent.core.buffer import Batch, ReplayBuffer
from resprect_agent.errors import ConfigError


class DemonstrationMix:
    """An online ``ReplayBuffer`` plus a demonstration one; batches start with the demo rows."""

    def __init__(self, online: ReplayBuffer, demos: ReplayBuffer, demo_share: float) -> None:
        if not 0.0 < demo_share < 1.0:
            raise ConfigError(
                f"demo_batch_share is {demo_share}; set it between 0 and 1 (0 keeps the "
                "demonstrations in the replay buffer)"
            )
        self.online, self.demos, self.demo_share = online, demos, demo_share
        self.act_dim = online.act_dim

    def __len__(self) -> int:
        return len(self.online) + len(self.demos)

    def add(
        self,
        obs: np.ndarray,
        action: np.ndarray,
        reward: float,
        next_obs: np.ndarray,
        terminated: bool,
    ) -> None:
        """Store one transition of the agent's own."""
        self.online.add(obs, action, reward, next_obs, terminated)

    def add_demonstration(
        self,
        obs: np.ndarray,
        action: np.ndarray,
        reward: float,
        next_obs: np.ndarray,
        terminated: bool,
    ) -> None:
        """Store one demonstration transition."""
        self.demos.add(obs, action, reward, next_obs, terminated)

    def sample(self, batch_size: int, n_step: int = 1, gamma: float = 1.0) -> Batch:
        """``demo_share`` of the rows from the demonstrations (first), the rest online.

        Before the agent has stepped, the whole batch comes from the demonstrations.
        """
        n_demo = batch_size if not len(self.online) else round(batch_size * self.demo_share)
        parts = [self.demos.sample(n_demo, n_step, gamma)]
        if n_demo < batch_size:
            parts.append(self.online.sample(batch_size - n_demo, n_step, gamma))
        fields = (torch.cat(columns) for columns in zip(*(p[:5] for p in parts), strict=True))
        horizon = None if n_step == 1 else torch.cat([p.horizon for p in parts])
        return Batch(*fields, demos=n_demo, horizon=horizon)

    def state_dict(self) -> dict:
        """Both buffers' states."""
        return {"online": self.online.state_dict(), "demos": self.demos.state_dict()}

    def load_state_dict(self, state: dict) -> None:
        """Restore what ``state_dict`` returned."""
        self.online.load_state_dict(state["online"])
        self.demos.load_state_dict(state["demos"])
