"""``pretrained``: evaluate the base policy on the object (no training)."""

from __future__ import annotations

from collections.abc import Callable

import gymnasium as gym

from resprect_agent.core.evaluate import Policy
from resprect_agent.core.flatten import ObsFlattener
from resprect_agent.methods.base import Context, Method
from resprect_agent.methods.base_policy import BasePolicy, check_spaces


class PretrainedMethod(Method):
    """The base policy's deterministic action, evaluated as it is."""

    name = "pretrained"
    needs_base = True
    trains = False

    def eval_policy(self, env: gym.Env, ctx: Context) -> tuple[Policy, Callable | None]:
        """The frozen base policy; nothing to do on reset."""
        assert ctx.base is not None
        check_spaces(
            ctx.base["spaces"],
            ObsFlattener(env.observation_space),
            env.action_space,
            "base checkpoint",
        )
        return BasePolicy(ctx.base, ctx.device), None
