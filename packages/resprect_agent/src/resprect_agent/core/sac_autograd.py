"""The SAC update of ``core.sac`` with torch autograd's gradients (``backward = "autograd"``).

The same maths, noise draws, optimiser steps and polyak update as ``SAC.update``'s hand-written
backward: the reference its gradient tests compare against, and the column it is timed beside.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import torch

from resprect_agent.core.buffer import Batch

if TYPE_CHECKING:
    from resprect_agent.core.sac import SAC


def critic_step(agent: SAC, batch: Batch):
    """The critics' TD step; (critic loss, Q of the batch, a ~ pi(s), its log-prob, the actor tape).

    a' ~ pi(s') and a ~ pi(s) come from one draw of the noise, in the manual update's order.
    """
    inputs, dtype, n = agent.critic_inputs, agent._dtype(), len(batch.obs)
    alpha = agent.log_alpha.detach().exp()
    actions, log_probs, tape = agent.actor.sample(torch.cat([batch.next_obs, batch.obs]), dtype)
    (next_action, action), (next_log_prob, log_prob) = actions.split(n), log_probs.split(n)
    with torch.no_grad():
        next_q, _ = agent.critic_target.q(inputs(batch.next_obs, next_action), dtype)
        target = agent.td_target(batch, next_q, next_log_prob, alpha)

    q, _ = agent.critic.q(inputs(batch.obs, batch.actions), dtype)
    critic_loss = (q - target).square().mean(1).sum()
    agent.critic_optimizer.zero_grad()
    critic_loss.backward()  # the target is constant: only the critics' parameters get one
    agent.critic_optimizer.step()
    return critic_loss, q, action, log_prob, tape


def update(agent: SAC, batch: Batch) -> dict[str, torch.Tensor]:
    """One gradient step of critics, actor and alpha by autograd, then polyak the targets."""
    config, inputs, dtype, n = agent.config, agent.critic_inputs, agent._dtype(), len(batch.obs)
    alpha = agent.log_alpha.detach().exp()
    critic_loss, q, action, log_prob, tape = critic_step(agent, batch)
    # through the just-updated critics, as the manual update
    q_pi = agent.critic.q(inputs(batch.obs, action), dtype)[0].min(0).values
    deterministic = agent.actor.deterministic(tape.rows(slice(n, None)))
    bc_loss = _behaviour_cloning(
        agent, batch, deterministic, q.detach().min(0).values, q_pi.detach()
    )
    actor_loss = (alpha * log_prob - q_pi).mean() + bc_loss
    entropy_gap = log_prob.detach().mean() + agent.target_entropy
    alpha_loss = -agent.log_alpha * entropy_gap
    agent.actor_optimizer.zero_grad()
    agent.alpha_optimizer.zero_grad()
    (actor_loss + alpha_loss).backward(inputs=agent._actor_alpha_params)
    agent.actor_optimizer.step()
    agent.alpha_optimizer.step()

    with torch.no_grad():
        torch._foreach_lerp_(agent._polyak_pairs[0], agent._polyak_pairs[1], config.tau)
    agent.updates += 1
    losses = {
        "critic_loss": critic_loss,
        "actor_loss": actor_loss,
        "alpha_loss": alpha_loss,
        "alpha": alpha,
        "q": q.mean(),
        "entropy": -log_prob.mean(),
        "bc_loss": bc_loss,
        "action_share": agent.actor.range_share(deterministic),
    }
    return {k: v.detach() for k, v in losses.items()}


def _behaviour_cloning(
    agent: SAC,
    batch: Batch,
    deterministic: torch.Tensor,
    q_data: torch.Tensor,
    q_pi: torch.Tensor,
) -> torch.Tensor:
    """``SAC._behaviour_cloning``'s terms, differentiable in the deterministic action only."""
    config, k, loss = agent.config, batch.demos, q_pi.new_zeros(())
    if config.bc_weight and k:
        error = deterministic[:k] - batch.actions[:k]
        if config.bc_q_filter:
            error = error * (q_data[:k] > q_pi[:k]).float().unsqueeze(1)
        loss = config.bc_weight * q_pi.abs().mean() * error.square().mean()
    if agent.residual and config.residual_penalty:
        share = (deterministic - agent.actor.bias) / agent.actor.scale
        loss = loss + config.residual_penalty * q_pi.abs().mean() * share.square().mean()
    return loss
