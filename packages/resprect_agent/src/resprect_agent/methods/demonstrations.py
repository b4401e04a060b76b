"""``demonstrations``: evaluate the open-loop scripted grasping pipeline (no training)."""

from __future__ import annotations

from collections.abc import Callable

import gymnasium as gym

from resprect_agent.core.evaluate import Policy
from resprect_agent.methods.base import Context, Method
from resprect_agent.methods.gpayn import demonstration_policy


class DemonstrationsMethod(Method):
    """The scripted approach, close and lift, re-planned from the env at each reset."""

    name = "demonstrations"
    trains = False

    def eval_policy(self, env: gym.Env, ctx: Context) -> tuple[Policy, Callable | None]:
        """The scripted policy's ``act``; its ``reset(env)`` after every env reset."""
        policy = demonstration_policy(ctx.config)
        return policy.act, policy.reset
