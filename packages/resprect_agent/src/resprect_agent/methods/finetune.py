"""``finetune``: load the whole base agent (networks, optimisers, alpha) and keep training."""

from __future__ import annotations

import gymnasium as gym

from resprect_agent.core.checkpoint import TRAINED_PARTS, Checkpoint
from resprect_agent.core.flatten import ObsFlattener
from resprect_agent.core.sac import SAC
from resprect_agent.methods.base import Context, Method, require_same_networks
from resprect_agent.methods.base_policy import check_spaces


class FinetuneMethod(Method):
    """The base policy's agent, trained further on the object."""

    name = "finetune"
    needs_base = True

    def check_base(self, ctx: Context) -> None:
        """The base's networks fit the run's (``require_same_networks``)."""
        require_same_networks(ctx, "finetune")

    def warm_start(self, agent: SAC, flatten: ObsFlattener, env: gym.Env, ctx: Context) -> None:
        """Copy the base agent (networks, targets, optimisers, alpha); update counter restarts."""
        assert isinstance(ctx.base, Checkpoint)  # a fresh run's: the whole base checkpoint
        check_spaces(ctx.base.spaces, flatten, env.action_space, "base checkpoint")
        ctx.base.load_agent(agent, TRAINED_PARTS)
