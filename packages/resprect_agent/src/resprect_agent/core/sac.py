"""The SAC update (Haarnoja et al. 2018, as CleanRL / Stable-Baselines3), pluggable critic inputs.

Residual methods change only what the critics see: a subset of the flat observation and, for
RESPRECT, the total action clip(base + residual) instead of the actor's own output.
"""

from __future__ import annotations

import contextlib
import copy
import math

import numpy as np
import torch
import torch.nn.functional as F

from resprect_agent.config import Config
from resprect_agent.core.buffer import Batch, ReplayBuffer
from resprect_agent.core.networks import Actor, TwinCritic


def resolve_device(name: str) -> torch.device:
    """``auto`` -> cuda when available, else cpu; anything else as torch reads it."""
    if name == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    return torch.device(name)


class CriticInputs:
    """Maps (flat observation, actor action) to the critics' input vector."""

    def __init__(
        self,
        act_low: torch.Tensor,
        act_high: torch.Tensor,
        obs_index: torch.Tensor | None = None,
        base_index: torch.Tensor | None = None,
    ) -> None:
        self.low, self.high = act_low, act_high
        self.obs_index = obs_index  # entries of the observation the critics see (None: all)
        self.base_index = base_index  # entries holding the base action (None: no total action)

    def obs_dim(self, full_dim: int) -> int:
        """Length of the observation part of the critics' input."""
        return full_dim if self.obs_index is None else self.obs_index.numel()

    def __call__(self, obs: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """cat(critic observation, critic action) for a batch."""
        critic_obs = obs if self.obs_index is None else obs[:, self.obs_index]
        if self.base_index is not None:
            action = torch.clamp(obs[:, self.base_index] + action, self.low, self.high)
        return torch.cat([critic_obs, action], dim=-1)


class SAC:
    """Actor, twin critics, target critics, learned log alpha and their Adam optimisers."""

    def __init__(
        self,
        obs_dim: int,
        act_low: np.ndarray,
        act_high: np.ndarray,
        config: Config,
        device: torch.device,
        critic_obs_index: np.ndarray | None = None,
        base_index: np.ndarray | None = None,
    ) -> None:
        self.config, self.device = config, device
        low = torch.as_tensor(act_low, dtype=torch.float32, device=device)
        high = torch.as_tensor(act_high, dtype=torch.float32, device=device)
        as_index = lambda a: None if a is None else torch.as_tensor(a, device=device)  # noqa: E731
        self.critic_inputs = CriticInputs(
            low, high, as_index(critic_obs_index), as_index(base_index)
        )
        act_dim = low.numel()
        hidden = tuple(config.hidden_sizes)
        self.actor = Actor(obs_dim, low, high, hidden).to(device)
        self.critic = TwinCritic(self.critic_inputs.obs_dim(obs_dim) + act_dim, hidden).to(device)
        self.critic_target = copy.deepcopy(self.critic).requires_grad_(False)
        # (targets, critics) and the actor loss's parameters as tensor lists; load_state_dict
        # and the checkpoint loader copy in place, so they stay valid
        self._polyak_pairs = (list(self.critic_target.parameters()), list(self.critic.parameters()))
        self.log_alpha = torch.tensor(
            math.log(config.ent_coef_init), device=device, requires_grad=True
        )
        self._actor_alpha_params = [*self.actor.parameters(), self.log_alpha]
        self.target_entropy = (
            float(-act_dim) if config.target_entropy is None else float(config.target_entropy)
        )
        self.actor_optimizer = self._adam(self.actor.parameters())
        self.critic_optimizer = self._adam(self.critic.parameters())
        self.alpha_optimizer = self._adam([self.log_alpha])
        self.updates = 0

    def _adam(self, params) -> torch.optim.Adam:
        """Adam at the config's learning rate, fused when asked."""
        fused = self.config.fused_adam or None
        return torch.optim.Adam(params, lr=self.config.learning_rate, fused=fused)

    def _autocast(self) -> contextlib.AbstractContextManager:
        """bf16 autocast when the config asks for it, a no-op context otherwise."""
        if not self.config.bf16:
            return contextlib.nullcontext()
        return torch.autocast(self.device.type, dtype=torch.bfloat16)

    def reset_entropy(self) -> None:
        """Entropy coefficient back to ``ent_coef_init`` with a fresh optimiser."""
        with torch.no_grad():
            self.log_alpha.fill_(math.log(self.config.ent_coef_init))
        self.alpha_optimizer = self._adam([self.log_alpha])

    @torch.no_grad()
    def act(self, obs: np.ndarray, deterministic: bool = False) -> np.ndarray:
        """The actor's action for one flat observation."""
        x = torch.as_tensor(obs, dtype=torch.float32, device=self.device).unsqueeze(0)
        with self._autocast():
            sample, _, mean = self.actor(x)
        return (mean if deterministic else sample)[0].float().cpu().numpy()

    def update(self, batch: Batch) -> dict[str, torch.Tensor]:
        """One gradient step of critics, actor and alpha, then polyak-average the targets."""
        alpha = self.log_alpha.detach().exp()
        with self._autocast():
            with torch.no_grad():
                next_action, next_log_prob = self.actor.sample(batch.next_obs)
                next_q = self.critic_target(self.critic_inputs(batch.next_obs, next_action))
                soft_next = next_q.min(0).values - alpha * next_log_prob
                target = batch.rewards + self.config.gamma * (1 - batch.terminated) * soft_next
            # the actor's forward for its loss, here so that autocast casts its weights once;
            # the actor does not change before its own step
            action, log_prob = self.actor.sample(batch.obs)
            q = self.critic(self.critic_inputs(batch.obs, batch.actions))
        # the sum over the critics of each one's mean squared TD error, as one fused op
        critic_loss = q.shape[0] * F.mse_loss(q, target.expand_as(q))
        self.critic_optimizer.zero_grad(set_to_none=True)
        critic_loss.backward()
        self.critic_optimizer.step()

        with self._autocast():  # a new autocast context: the critics' weights just changed
            q_pi = self.critic(self.critic_inputs(batch.obs, action)).min(0).values
        actor_loss = (alpha * log_prob - q_pi).mean()
        alpha_loss = -(self.log_alpha * (log_prob.detach() + self.target_entropy)).mean()
        self.actor_optimizer.zero_grad(set_to_none=True)
        self.alpha_optimizer.zero_grad(set_to_none=True)
        # one backward for both losses (disjoint parameters); ``inputs`` leaves the critics'
        # weight gradients uncomputed: the actor loss needs d/d(action) through them only
        (actor_loss + alpha_loss).backward(inputs=self._actor_alpha_params)
        self.actor_optimizer.step()
        self.alpha_optimizer.step()

        with torch.no_grad():
            torch._foreach_lerp_(self._polyak_pairs[0], self._polyak_pairs[1], self.config.tau)
        self.updates += 1
        return {
            "critic_loss": critic_loss.detach(),
            "actor_loss": actor_loss.detach(),
            "alpha_loss": alpha_loss.detach(),
            "alpha": alpha,
            "q": q.detach().mean(),
            "entropy": -log_prob.detach().mean(),
        }

    def train(self, buffer: ReplayBuffer, gradient_steps: int) -> dict[str, torch.Tensor]:
        """``gradient_steps`` updates on minibatches of the buffer; the last step's losses."""
        losses: dict[str, torch.Tensor] = {}
        for _ in range(gradient_steps):
            losses = self.update(buffer.sample(self.config.batch_size))
        return losses
