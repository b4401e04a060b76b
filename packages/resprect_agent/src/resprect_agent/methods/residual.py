"""``residual``: residual actor on (state, base action); critics: (that state, residual action)."""

from __future__ import annotations

import gymnasium as gym

from resprect_agent.core.checkpoint import BaseActor
from resprect_agent.core.flatten import ObsFlattener
from resprect_agent.core.sac import SAC
from resprect_agent.methods.base import Context, Method, new_agent
from resprect_agent.methods.base_policy import base_policy_for
from resprect_agent.methods.residual_wrapper import ResidualActionWrapper


class ResidualMethod(Method):
    """Residual RL: the env executes clip(base + residual); everything trained from scratch."""

    name = "residual"
    needs_base = True

    def make_agent(self, flatten: ObsFlattener, env: gym.Env, ctx: Context) -> SAC:
        """A random residual actor; critics on (state with the base action, residual)."""
        return new_agent(flatten, env, ctx, residual=True)

    def wrap_env(self, env: gym.Env, ctx: Context) -> gym.Env:
        """Wrap so observations carry the frozen base action and actions are residuals."""
        assert ctx.base is not None
        base = base_policy_for(env, ctx.base, ctx.device)
        return ResidualActionWrapper(env, base, ctx.config.residual_scale)

    def warm_start(self, agent: SAC, flatten: ObsFlattener, env: gym.Env, ctx: Context) -> None:
        """With ``residual_init_std`` the residual starts at mean 0 with that std everywhere:
        its deterministic actions are the base's, its samples spread around them."""
        if ctx.config.residual_init_std:
            agent.actor.set_constant(ctx.config.residual_init_std)

    def base_record(self, env: gym.Env, ctx: Context) -> BaseActor | None:
        """The frozen base actor, so the checkpoint is evaluable on its own."""
        return env.base.record
