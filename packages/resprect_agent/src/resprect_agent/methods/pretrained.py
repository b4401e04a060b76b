"""``pretrained``: evaluate the base policy on the object (no training)."""

from __future__ import annotations

from collections.abc import Callable

import gymnasium as gym

from resprect_agent.core.evaluate import Policy
from resprect_agent.methods.base import Context, Method
from resprect_agent.methods.base_policy import base_policy_for


class PretrainedMethod(Method):
    """The base policy's deterministic action, evaluated as it is."""

    name = "pretrained"
    needs_base = True
    trains = False

    def eval_policy(self, env: gym.Env, ctx: Context) -> tuple[Policy, Callable | None]:
        """The frozen base policy; nothing to do on reset."""
        assert ctx.base is not None
        return base_policy_for(env, ctx.base, ctx.device), None
