"""``reptile``: first-order meta-learning of SAC over a set of objects, then fine-tuning on one.

Meta stage: one replay buffer per object; objects visited round robin; each visit runs
``reptile_inner_steps`` env steps of SAC from theta_meta, then
theta_meta += eps (theta - theta_meta) with eps decaying linearly from 1 to 0.
The fine-tuning stage is the ordinary training loop.
"""

from __future__ import annotations

import torch

from resprect_agent.core.buffer import ReplayBuffer
from resprect_agent.core.loop import Trainer
from resprect_agent.core.sac import SAC
from resprect_agent.errors import ConfigError
from resprect_agent.methods.base import Context, Method


def expand_objects(spec: str) -> list[str]:
    """Comma list of names and named sets (``icub_grasp_env.objects.object_sets``) to names."""
    try:
        from icub_grasp_env.objects import object_sets

        sets = object_sets()
    except ImportError:
        sets = {}
    names: list[str] = []
    for item in filter(None, (s.strip() for s in spec.split(","))):
        names += sets.get(item, [item])
    return names


def meta_parameters(agent: SAC) -> list[torch.Tensor]:
    """The tensors Reptile averages: actor, critics, target critics and log alpha."""
    return [
        *agent.actor.parameters(),
        *agent.critic.parameters(),
        *agent.critic_target.parameters(),
        agent.log_alpha,
    ]


class ReptileMethod(Method):
    """Reptile meta-training over ``reptile_objects`` before fine-tuning on the run's object."""

    name = "reptile"

    def before_training(self, trainer: Trainer, ctx: Context) -> None:
        """The meta stage; leaves theta_meta in the agent for fine-tuning."""
        cfg, agent = ctx.config, trainer.agent
        objects = expand_objects(cfg.reptile_objects)
        if not objects:
            raise ConfigError(
                "reptile needs meta-training objects: --set reptile_objects=NAME,NAME"
            )
        inner = []
        for obj in objects:
            env = ctx.make_env(obj)
            env.action_space.seed(ctx.seed)
            buffer = ReplayBuffer(
                cfg.buffer_size, trainer.flatten.dim, trainer.buffer.act_dim, ctx.device
            )
            inner.append(Trainer(agent, env, buffer, trainer.flatten, cfg))
            inner[-1].reset(seed=ctx.seed)
        params = meta_parameters(agent)
        theta_meta = [p.detach().clone() for p in params]
        for i in range(cfg.reptile_meta_iterations):
            eps = 1.0 - i / cfg.reptile_meta_iterations
            with torch.no_grad():
                torch._foreach_copy_(params, theta_meta)
            inner[i % len(inner)].collect(cfg.reptile_inner_steps)
            with torch.no_grad():
                torch._foreach_lerp_(theta_meta, [p.detach() for p in params], eps)
        with torch.no_grad():
            torch._foreach_copy_(params, theta_meta)
        for trainer_k in inner:
            trainer_k.env.close()
