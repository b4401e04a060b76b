"""A frozen, deterministic base policy rebuilt from a checkpoint (the residual methods' prior)."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import torch

from resprect_agent.core.checkpoint import Base, BaseActor, Spaces
from resprect_agent.core.flatten import ObsFlattener
from resprect_agent.core.networks import Actor
from resprect_agent.errors import SpaceMismatchError

# the config options that add an ICubGrasp observation key: a checkpoint's keys say how it was set
OPTION_KEYS = {
    "center_in_hand": "hand_frame_obs",
    "object_pose": "object_pose_obs",
    "elapsed": "elapsed_obs",
}


def check_spaces(
    recorded: Spaces, flatten: ObsFlattener, action_space: gym.spaces.Box, what: str
) -> None:
    """Raise a one-line error when a checkpoint's spaces differ from the env's."""
    mine = Spaces.of(flatten, action_space)
    if recorded.obs != mine.obs:
        hint = "".join(
            f"; add --set {option}={key in recorded.obs} as it was"
            for key, option in OPTION_KEYS.items()
            if (key in recorded.obs) != (key in mine.obs)
        )
        raise SpaceMismatchError(
            f"{what}: observation space {recorded.obs} does not match the env's {mine.obs}{hint}"
        )
    if (recorded.action_low, recorded.action_high) != (mine.action_low, mine.action_high):
        raise SpaceMismatchError(
            f"{what}: action space of size {len(recorded.action_low)} does not match the env's "
            f"{action_space} (bounds differ)"
        )


class BasePolicy:
    """The deterministic action of a checkpoint's actor; no gradient ever reaches it."""

    def __init__(self, base: Base, device: torch.device) -> None:
        spaces = base.spaces
        self.flatten = ObsFlattener(
            gym.spaces.Dict(
                {k: gym.spaces.Box(-np.inf, np.inf, tuple(s)) for k, s in spaces.obs.items()}
            )
            if "" not in spaces.obs
            else gym.spaces.Box(-np.inf, np.inf, tuple(spaces.obs[""]))
        )
        low = torch.tensor(spaces.action_low)
        high = torch.tensor(spaces.action_high)
        self.actor = Actor(self.flatten.dim, low, high, base.hidden_sizes).to(device)
        self.actor.load_state_dict(base.actor)
        self.actor.requires_grad_(False).eval()
        self.device = device
        self.record = BaseActor(actor=base.actor, config=base.config, spaces=spaces)

    def __call__(self, obs: Any) -> np.ndarray:
        """The base action (the actor's mean) for one env observation."""
        return self.act(obs, deterministic=True)

    @torch.no_grad()
    def act(self, obs: Any, deterministic: bool) -> np.ndarray:
        """The actor's mean action, or one drawn from its squashed Gaussian (torch's generator)."""
        x = torch.as_tensor(self.flatten(obs), device=self.device).unsqueeze(0)
        sample, _, mean = self.actor(x)
        return (mean if deterministic else sample)[0].cpu().numpy()


def base_policy_for(env: gym.Env, base: Base, device: torch.device) -> BasePolicy:
    """The frozen base policy of a base checkpoint, after checking it fits `env`'s spaces."""
    check_spaces(
        base.spaces, ObsFlattener(env.observation_space), env.action_space, "base checkpoint"
    )
    return BasePolicy(base, device)
