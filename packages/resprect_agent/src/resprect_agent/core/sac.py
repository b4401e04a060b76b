"""The SAC update (Haarnoja et al. 2018, as CleanRL / Stable-Baselines3), pluggable critic inputs.

Residual methods change only what the critics see: a subset of the flat observation and, for
RESPRECT, the total action clip(base + residual) instead of the actor's own output.
"""

from __future__ import annotations

import copy
import math
import os

import numpy as np
import torch

from resprect_agent.config import Config
from resprect_agent.core import sac_autograd
from resprect_agent.core.adam import FusedAdam
from resprect_agent.core.buffer import Batch, ReplayBuffer
from resprect_agent.core.networks import Actor, TwinCritic
from resprect_agent.errors import ConfigError

WIDE = 1024  # units: a default run splits narrower networks' updates over at most 2 threads


def resolve_device(name: str) -> torch.device:
    """``auto`` -> cuda when available, else cpu; anything else as torch reads it. A CUDA
    device that torch cannot see is a one-line error here, before any run starts."""
    if name == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    device = torch.device(name)
    if device.type == "cuda":
        count = torch.cuda.device_count() if torch.cuda.is_available() else 0
        if (device.index or 0) >= count:
            raise ConfigError(
                f"device {name!r}: torch sees {count} CUDA GPU(s) here "
                f"(torch {torch.__version__}); use --device cpu or auto"
            )
    return device


def resolve_threads(
    requested: int, hidden_sizes: tuple[int, ...], device: torch.device, cores: int | None = None
) -> int:
    """torch's intra-op threads for a run: ``requested`` when it is > 0, else this rule.

    One thread on CUDA (the CPU only steps the env and feeds the GPU) and for networks under
    ``WIDE`` units; for wider ones the ``cores`` this process may use (default: its CPU
    affinity), at most ``OMP_NUM_THREADS`` where that is set. The rule does not read the
    machine's load, so a seed gives the same run whatever else is running.

    Measured by ``benchmarks/threads_speed.py`` on the project's shared 2-core VM (one SAC update,
    batch 256, 2 threads against 1): with the other core idle, 1.31x at 2x256 and 1.38x at
    2x2048; with it busy (another run), 0.26x and 0.58x. Small networks gain little from a
    second core and lose 4x when it is busy (torch's own default takes every core: a G-PAYN run
    with the other core busy made 11 env steps/s, against 78 at 1 thread); wide ones gain more.
    With ``OMP_NUM_THREADS=1`` exported, 2 threads ran the 2x256 update at 0.02x.
    """
    if requested > 0:
        return requested
    if device.type == "cuda" or max(hidden_sizes) < WIDE:
        return 1
    if cores is None:
        usable = getattr(os, "sched_getaffinity", None)  # Linux: the cores this process may use
        cores = len(usable(0)) if usable else os.cpu_count() or 1
    omp = os.environ.get("OMP_NUM_THREADS", "")
    return min(cores, int(omp)) if omp.isdigit() and int(omp) > 0 else cores


def _step(optimizer: torch.optim.Optimizer) -> None:
    """``optimizer.step()``, past torch's per-call wrapper where it allows (``FusedAdam``)."""
    if isinstance(optimizer, FusedAdam):
        optimizer.step_unhooked()
    else:
        optimizer.step()


class CriticInputs:
    """Maps (flat observation, actor action) to the critics' input vector."""

    def __init__(
        self,
        act_low: torch.Tensor,
        act_high: torch.Tensor,
        obs_index: torch.Tensor | None = None,
        base_index: torch.Tensor | None = None,
    ) -> None:
        self.low, self.high = act_low, act_high  # bounds of the total action (its clip)
        self.obs_index = obs_index  # entries of the observation the critics see (None: all)
        self.base_index = base_index  # entries holding the base action (None: no total action)

    def obs_dim(self, full_dim: int) -> int:
        """Length of the observation part of the critics' input."""
        return full_dim if self.obs_index is None else self.obs_index.numel()

    def __call__(self, obs: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """cat(critic observation, critic action) for a batch."""
        critic_obs = obs if self.obs_index is None else obs[:, self.obs_index]
        return torch.cat([critic_obs, self._critic_action(obs, action)], dim=-1)

    def action_grad(
        self, obs: torch.Tensor, action: torch.Tensor, grad_critic_action: torch.Tensor
    ) -> torch.Tensor:
        """d/d(actor action) from d/d(critic action): zero where the total action is clipped."""
        if self.base_index is None:
            return grad_critic_action
        total = obs[:, self.base_index] + action
        inside = (total >= self.low) & (total <= self.high)  # as torch.clamp's own gradient
        return grad_critic_action * inside

    def _critic_action(self, obs: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """The actor's action, or the total action clip(base + action) with a base."""
        if self.base_index is None:
            return action
        return torch.clamp(obs[:, self.base_index] + action, self.low, self.high)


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
        total_bounds: tuple[np.ndarray, np.ndarray] | None = None,
        residual: bool = False,
    ) -> None:
        self.config, self.device = config, device
        self.residual = residual  # a residual actor: ``residual_penalty`` holds it near zero
        as_tensor = lambda a: torch.as_tensor(a, dtype=torch.float32, device=device)  # noqa: E731
        low, high = as_tensor(act_low), as_tensor(act_high)
        total_low, total_high = map(as_tensor, total_bounds) if total_bounds else (low, high)
        as_index = lambda a: None if a is None else torch.as_tensor(a, device=device)  # noqa: E731
        self.critic_inputs = CriticInputs(
            total_low, total_high, as_index(critic_obs_index), as_index(base_index)
        )
        act_dim = low.numel()
        hidden = tuple(config.hidden_sizes)
        self.actor = Actor(obs_dim, low, high, hidden).to(device)
        critic_in = self.critic_inputs.obs_dim(obs_dim) + act_dim
        self.critic = TwinCritic(critic_in, hidden, layer_norm=config.critic_layer_norm).to(device)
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
        if residual:  # a target per unit of the residual's bound: the same spread within it
            self.target_entropy += act_dim * math.log(config.residual_scale)
        self.actor_optimizer = self._adam(self.actor.parameters(), config.actor_learning_rate)
        self.critic_optimizer = self._adam(self.critic.parameters())
        self.alpha_optimizer = self._adam([self.log_alpha])
        self.updates = 0

    def _adam(self, params, lr: float | None = None) -> torch.optim.Adam:
        """Adam at ``lr`` (default: the config's learning rate), fused when asked."""
        lr = self.config.learning_rate if lr is None else lr
        if self.config.fused_adam:
            return FusedAdam(params, lr=lr)
        return torch.optim.Adam(params, lr=lr)

    def _dtype(self) -> torch.dtype:
        """The networks' compute dtype: bfloat16 when the config asks for it."""
        return torch.bfloat16 if self.config.bf16 else torch.float32

    def reset_entropy(self) -> None:
        """Entropy coefficient back to ``ent_coef_init`` with a fresh optimiser."""
        with torch.no_grad():
            self.log_alpha.fill_(math.log(self.config.ent_coef_init))
        self.alpha_optimizer = self._adam([self.log_alpha])

    @torch.no_grad()
    def act(self, obs: np.ndarray, deterministic: bool = False) -> np.ndarray:
        """The actor's action for one flat observation."""
        x = torch.as_tensor(obs, dtype=torch.float32, device=self.device).unsqueeze(0)
        sample, _, mean = self.actor(x)
        return (mean if deterministic else sample)[0].cpu().numpy()

    def td_target(
        self,
        batch: Batch,
        next_q: torch.Tensor,
        next_log_prob: torch.Tensor,
        alpha: torch.Tensor,
    ) -> torch.Tensor:
        """The soft TD target r + discount * (min Q'(s', a') - alpha log pi(a'|s')), the
        bootstrap dropped after a terminal step, clipped at ``td_target_max`` when set."""
        soft_next = next_q.min(0).values - alpha * next_log_prob
        discount = batch.discount(self.config.gamma)
        target = batch.rewards + discount * (1 - batch.terminated) * soft_next
        if self.config.td_target_max is not None:
            target = target.clamp(max=self.config.td_target_max)
        return target

    def update(self, batch: Batch) -> dict[str, torch.Tensor]:
        """One gradient step of critics, actor and alpha, then polyak-average the targets."""
        if self.config.backward == "autograd" or self.critic.layer_norm:
            return sac_autograd.update(self, batch)
        return self._manual_update(batch)

    @torch.no_grad()
    def _manual_update(self, batch: Batch) -> dict[str, torch.Tensor]:
        """``update`` with gradients written by the networks' hand-written backward (core.dense).

        Each equals autograd's for the losses named below (core.sac_autograd; tests/agents).
        """
        dtype, n = self._dtype(), batch.obs.shape[0]
        alpha = self.log_alpha.exp()
        # the actor is not stepped before its loss, so one forward samples a' ~ pi(s') for the
        # TD target and a ~ pi(s) for the actor loss (as SB3 does, in two calls)
        actions, log_probs, actor_tape = self.actor.sample(
            torch.cat([batch.next_obs, batch.obs]), dtype
        )
        (next_action, action), (next_log_prob, log_prob) = actions.split(n), log_probs.split(n)
        next_q, _ = self.critic_target.q(self.critic_inputs(batch.next_obs, next_action), dtype)
        target = self.td_target(batch, next_q, next_log_prob, alpha)

        # critic loss: the sum over the critics of each one's mean squared TD error
        q, tapes = self.critic.q(self.critic_inputs(batch.obs, batch.actions), dtype)
        td = q - target
        critic_loss = td.square().mean(1).sum()
        self.critic.backward_params(tapes, td * (2.0 / n))
        _step(self.critic_optimizer)

        # actor loss: mean(alpha log_prob - min Q(s, a~pi)) through the just-updated critics;
        # alpha loss: -mean(log_alpha (log_prob + target entropy))
        _, tapes = self.critic.q(self.critic_inputs(batch.obs, action), dtype)
        q_pi, grad_critic_action = self.critic.input_grad_of_min(tapes, -1.0 / n, action.shape[1])
        grad_action = self.critic_inputs.action_grad(batch.obs, action, grad_critic_action)
        tape = actor_tape.rows(slice(n, None))
        deterministic = self.actor.deterministic(tape)
        bc_loss, grad_deterministic = self._behaviour_cloning(
            batch, deterministic, q.min(0).values, q_pi
        )
        self.actor.backward(tape, grad_action, alpha / n, grad_deterministic)
        actor_loss = (alpha * log_prob - q_pi).mean() + bc_loss
        entropy_gap = log_prob.mean() + self.target_entropy
        self.log_alpha.grad = -entropy_gap
        alpha_loss = -self.log_alpha * entropy_gap
        _step(self.actor_optimizer)
        _step(self.alpha_optimizer)

        torch._foreach_lerp_(self._polyak_pairs[0], self._polyak_pairs[1], self.config.tau)
        self.updates += 1
        return {
            "critic_loss": critic_loss,
            "actor_loss": actor_loss,
            "alpha_loss": alpha_loss,
            "alpha": alpha,
            "q": q.mean(),
            "entropy": -log_prob.mean(),
            "bc_loss": bc_loss,
            "action_share": self.actor.range_share(deterministic),
        }

    def _behaviour_cloning(
        self, batch: Batch, deterministic: torch.Tensor, q_data: torch.Tensor, q_pi: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor | None]:
        """The behaviour-cloning term of the actor loss and its d/d(deterministic action).

        ``bc_weight * mean|Q| * mean((mu - a_demo)^2)`` over the batch's demonstration rows, mu
        the actor's deterministic action (TD3+BC's loss and scale, Fujimoto & Gu 2021: cloning
        the mean leaves the policy's spread to the entropy term); with ``bc_q_filter`` only over
        the rows whose demonstration action the critics (before this step) value above the
        actor's (the Q filter of Nair et al. 2018). For a residual actor also
        ``residual_penalty * mean|Q| * mean((mu / bound)^2)`` over every row, mu being the
        residual and bound its half range: kept near zero (the base) where the critics give no
        reason to move, with the same pull at any ``residual_scale``.
        """
        loss, grad, k = q_pi.new_zeros(()), None, batch.demos
        if self.config.bc_weight and k:
            error = deterministic[:k] - batch.actions[:k]
            if self.config.bc_q_filter:
                error = error * (q_data[:k] > q_pi[:k]).float().unsqueeze(1)
            weight = self.config.bc_weight * q_pi.abs().mean() / error.numel()
            grad = torch.zeros_like(deterministic)
            grad[:k] = 2.0 * weight * error
            loss = weight * error.square().sum()
        if self.residual and self.config.residual_penalty:
            weight = self.config.residual_penalty * q_pi.abs().mean() / deterministic.numel()
            share = (deterministic - self.actor.bias) / self.actor.scale  # per unit of the bound
            grad = 2.0 * weight * share / self.actor.scale + (0.0 if grad is None else grad)
            loss = loss + weight * share.square().sum()
        return loss, grad

    def clone(self, batch: Batch) -> torch.Tensor:
        """One behaviour-cloning step of the actor alone (autograd): the mean squared error of
        its deterministic action to the batch's actions; the critics are left as they are."""
        with torch.enable_grad():
            _, _, tape = self.actor.sample(batch.obs, self._dtype())
            loss = (self.actor.deterministic(tape) - batch.actions).square().mean()
            self.actor_optimizer.zero_grad()
            loss.backward(inputs=list(self.actor.parameters()))
        self.actor_optimizer.step()
        return loss.detach()

    def evaluate_policy(self, batch: Batch) -> torch.Tensor:
        """One TD step of the critics alone on the actor's present policy (autograd), then the
        polyak update; the actor and alpha stay as they are. Returns the critic loss."""
        with torch.enable_grad():
            critic_loss = sac_autograd.critic_step(self, batch)[0]
        torch._foreach_lerp_(self._polyak_pairs[0], self._polyak_pairs[1], self.config.tau)
        return critic_loss.detach()

    def minibatch(self, buffer: ReplayBuffer, size: int | None = None) -> Batch:
        """A minibatch of the buffer (``batch_size`` rows by default) with the config's n-step
        returns."""
        size = self.config.batch_size if size is None else size
        return buffer.sample(size, self.config.n_step, self.config.gamma)

    def train(self, buffer: ReplayBuffer, gradient_steps: int) -> dict[str, torch.Tensor]:
        """``gradient_steps`` updates on minibatches of the buffer; the last step's losses."""
        losses: dict[str, torch.Tensor] = {}
        for _ in range(gradient_steps):
            losses = self.update(self.minibatch(buffer))
        return losses
