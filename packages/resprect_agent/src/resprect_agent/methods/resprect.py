"""``resprect``: residual actor; critics on (state without base action, clip(base + residual)),
warm-started from the base's critics, target critics and critic optimiser (docs/task.md
section 7)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from resprect_agent.core.checkpoint import CRITIC_PARTS, Checkpoint
from resprect_agent.core.flatten import ObsFlattener
from resprect_agent.core.sac import SAC
from resprect_agent.methods.base import Context, new_agent, require_same_networks
from resprect_agent.methods.residual import ResidualMethod
from resprect_agent.methods.residual_wrapper import BASE_KEY


class ResprectMethod(ResidualMethod):
    """Residual RL whose critics judge the total action and so can start from the base's critics."""

    name = "resprect"

    def make_agent(self, flatten: ObsFlattener, env: gym.Env, ctx: Context) -> SAC:
        """Critics on (state without ``pretrained_output``, clip(base + residual))."""
        base = flatten.slices[BASE_KEY]
        return new_agent(
            flatten,
            env,
            ctx,
            critic_obs_index=flatten.indices_without(BASE_KEY),
            base_index=np.arange(base.start, base.stop),
            total_bounds=(env.total_space.low, env.total_space.high),
            residual=True,
        )

    def check_base(self, ctx: Context) -> None:
        """The base's critics fit the run's (``require_same_networks``)."""
        require_same_networks(ctx, "resprect")

    def warm_start(self, agent: SAC, flatten: ObsFlattener, env: gym.Env, ctx: Context) -> None:
        """Critics, target critics and critic optimiser from the base; actor random (or constant,
        ``residual_init_std``); alpha reset."""
        assert isinstance(ctx.base, Checkpoint)  # a fresh run's: the whole base checkpoint
        super().warm_start(agent, flatten, env, ctx)
        ctx.base.load_agent(agent, CRITIC_PARTS)
        agent.reset_entropy()
