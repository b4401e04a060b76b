"""The SAC networks: a squashed Gaussian actor and twin Q critics, ReLU MLPs of any sizes.

Each network runs through ``core.dense`` both when acting and inside the update, so the forward
math exists once; the update's hand-written backward lives beside the forward it inverts.
"""

from __future__ import annotations

import itertools
import math
from typing import NamedTuple

import torch
from torch import nn

from resprect_agent.core import dense

LOG_STD_MIN, LOG_STD_MAX = -5.0, 2.0
_LOG_STD_MID, _LOG_STD_HALF_RANGE = (LOG_STD_MAX + LOG_STD_MIN) / 2, (LOG_STD_MAX - LOG_STD_MIN) / 2
_HALF_LOG_2PI = 0.5 * math.log(2 * math.pi)
_EPS = 1e-6  # inside the log of the tanh squash's Jacobian


def mlp(
    in_dim: int, hidden_sizes: tuple[int, ...], out_dim: int, layer_norm: bool = False
) -> nn.Sequential:
    """Linear layers with in-place ReLU between them (after a LayerNorm with ``layer_norm``);
    no activation on the output."""
    sizes = (in_dim, *hidden_sizes)
    layers: list[nn.Module] = []
    for a, b in itertools.pairwise(sizes):
        norm = [nn.LayerNorm(b)] if layer_norm else []
        layers += [nn.Linear(a, b), *norm, nn.ReLU(inplace=True)]
    layers.append(nn.Linear(sizes[-1], out_dim))
    return nn.Sequential(*layers)


class ActorTape(NamedTuple):
    """What the actor's backward needs from its forward."""

    trunk: dense.Tape
    heads: dense.Tape  # the mean and log-std heads as one layer: [W_mean; W_log_std]
    noise: torch.Tensor
    std: torch.Tensor
    squashed: torch.Tensor  # tanh(mean + std * noise)
    log_std_tanh: torch.Tensor  # tanh of the log-std head's output

    def rows(self, rows: slice) -> ActorTape:
        """The tape of the same forward restricted to a range of batch rows (views)."""
        return ActorTape(
            dense.select_rows(self.trunk, rows),
            dense.select_rows(self.heads, rows),
            *(t[rows] for t in self[2:]),
        )


class Actor(nn.Module):
    """Squashed Gaussian policy: tanh of a reparameterised Gaussian, scaled to the action bounds."""

    def __init__(
        self, obs_dim: int, act_low: torch.Tensor, act_high: torch.Tensor, hidden: tuple[int, ...]
    ) -> None:
        super().__init__()
        act_dim = act_low.numel()
        self.trunk = mlp(obs_dim, hidden[:-1], hidden[-1])
        self.mean = nn.Linear(hidden[-1], act_dim)
        self.log_std = nn.Linear(hidden[-1], act_dim)
        self.register_buffer("scale", ((act_high - act_low) / 2).float())
        self.register_buffer("bias", ((act_high + act_low) / 2).float())
        self._trunk_layers = dense.linears(self.trunk)

    @torch.no_grad()
    def set_constant(self, std: float) -> None:
        """The same Gaussian for every state: mean 0 (before the tanh) and ``std``; the heads'
        weights are zero, so their gradients still flow from the trunk's features."""
        for head in (self.mean, self.log_std):
            head.weight.zero_()
        self.mean.bias.zero_()
        self.log_std.bias.fill_(math.atanh((math.log(std) - _LOG_STD_MID) / _LOG_STD_HALF_RANGE))

    @torch.no_grad()
    def forward(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """(sampled action, its log-probability, deterministic action) for a batch."""
        action, log_prob, tape = self.sample(obs)
        mean = tape.heads.output[:, : self.scale.numel()].float()
        return action, log_prob, torch.tanh(mean) * self.scale + self.bias

    def sample(
        self, obs: torch.Tensor, dtype: torch.dtype = torch.float32
    ) -> tuple[torch.Tensor, torch.Tensor, ActorTape]:
        """A reparameterised sample squashed by tanh and scaled, its log-probability, the tape."""
        h, trunk = dense.forward(self._trunk_layers, obs, dtype, relu_out=True)
        # the mean and log-std heads as one product
        w = torch.cat([self.mean.weight, self.log_std.weight]).to(dtype)
        out = torch.addmm(torch.cat([self.mean.bias, self.log_std.bias]).to(dtype), h, w.t())
        heads = dense.Tape([h], [w], out)
        mean, raw = out.float().chunk(2, dim=1)
        t = torch.tanh(raw)
        log_std = t * _LOG_STD_HALF_RANGE + _LOG_STD_MID
        std = log_std.exp()
        noise = torch.randn_like(mean)
        y = torch.tanh(torch.addcmul(mean, std, noise))
        # the Gaussian's log-density at mean + std * noise, (u - mean) / std being the noise
        log_gauss = -0.5 * noise.square() - log_std
        log_det = torch.log(self.scale * (1 - y.square()) + _EPS)
        log_prob = (log_gauss - log_det).sum(-1) - _HALF_LOG_2PI * mean.shape[-1]
        action = torch.addcmul(self.bias, y, self.scale)
        return action, log_prob, ActorTape(trunk, heads, noise, std, y, t)

    def deterministic(self, tape: ActorTape) -> torch.Tensor:
        """The deterministic action (the squashed mean) of the rows of a ``sample`` tape."""
        mean = tape.heads.output[:, : self.scale.numel()].float()
        return torch.tanh(mean) * self.scale + self.bias

    def range_share(self, action: torch.Tensor) -> torch.Tensor:
        """Mean |action - range centre| in units of the half range: 0 at the centre, 1 at the
        bounds (for a residual actor, the residual's size per unit of its bound)."""
        return ((action - self.bias) / self.scale).abs().mean()

    def backward(
        self,
        tape: ActorTape,
        grad_action: torch.Tensor,
        grad_log_prob: torch.Tensor | float,
        grad_deterministic: torch.Tensor | None = None,
    ) -> None:
        """Write the gradients of a loss with these d/d(action), d/d(log_prob) and (optional)
        d/d(deterministic action) into ``.grad``."""
        y, scale = tape.squashed, self.scale
        one_minus_y2 = 1 - y.square()
        # d/dy of action (scale * y) and of log_prob's -log(scale (1 - y^2) + eps)
        grad_y = grad_action * scale + grad_log_prob * 2 * scale * y / (scale * one_minus_y2 + _EPS)
        grad_u = grad_y * one_minus_y2
        grad_log_std = grad_u * tape.std * tape.noise - grad_log_prob
        if grad_deterministic is not None:  # tanh(mean) * scale + bias depends on the mean only
            squashed_mean = torch.tanh(tape.heads.output[:, : scale.numel()].float())
            grad_u = grad_u + grad_deterministic * scale * (1 - squashed_mean.square())
        grad_raw = grad_log_std * (_LOG_STD_HALF_RANGE * (1 - tape.log_std_tanh.square()))
        h, w = tape.heads.inputs[0], tape.heads.weights[0]
        grad_heads = torch.cat([grad_u, grad_raw], dim=1).to(h.dtype)
        for layer, g in zip((self.mean, self.log_std), grad_heads.chunk(2, dim=1), strict=True):
            dense.into_grad(layer.weight, torch.mm, g.t(), h)
            dense.into_grad(layer.bias, torch.sum, g, 0)
        grad_h = torch.mm(grad_heads, w)
        dense.backward(self._trunk_layers, tape.trunk, grad_h, relu_out=True)


class TwinCritic(nn.Module):
    """Twin Q networks on (critic observation, critic action); one module, one optimiser.

    Separate MLPs rather than a stacked batched-matmul ensemble: on CPU, two matrix products
    beat one batched product of the same size (benchmarks/sac_speed.py). With ``layer_norm``
    each hidden layer is normalised before its ReLU (Ball et al. 2023: it bounds the Q-values
    that actions outside the data extrapolate to); the backward is then autograd's.
    """

    def __init__(
        self, in_dim: int, hidden: tuple[int, ...], n: int = 2, layer_norm: bool = False
    ) -> None:
        super().__init__()
        self.members = nn.ModuleList(mlp(in_dim, hidden, 1, layer_norm) for _ in range(n))
        self.layer_norm = layer_norm
        self._layers = [dense.linears(m) for m in self.members]
        self._norms = [dense.norms(m) for m in self.members]

    @torch.no_grad()
    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """Q-values of shape (n, B) for inputs of shape (B, in_dim)."""
        return self.q(x)[0]

    def q(
        self, x: torch.Tensor, dtype: torch.dtype = torch.float32
    ) -> tuple[torch.Tensor, list[dense.Tape]]:
        """Q-values (n, B) in float32 and each member's tape."""
        tapes = [
            dense.forward(layers, x, dtype, norms=norms)[1]
            for layers, norms in zip(self._layers, self._norms, strict=True)
        ]
        return torch.cat([t.output for t in tapes], dim=1).t().float(), tapes

    def backward_params(self, tapes: list[dense.Tape], grad_q: torch.Tensor) -> None:
        """Write each member's parameter gradients for d loss / d Q = ``grad_q`` (n, B)."""
        for layers, tape, g in zip(self._layers, tapes, grad_q, strict=True):
            dense.backward(layers, tape, g[:, None])

    def input_grad_of_min(
        self, tapes: list[dense.Tape], grad_min: float, n_cols: int
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """min over members of Q (B,), and d/d(last ``n_cols`` input columns) of grad_min x it.

        Each row's gradient flows through the member holding its minimum only, so each member
        back-propagates its own rows: half the products of a dense backward.
        """
        q = torch.cat([t.output for t in tapes], dim=1).float()
        q_min, which = q.min(1)
        cols = slice(tapes[0].inputs[0].shape[1] - n_cols, None)
        grad = q.new_zeros(q.shape[0], n_cols)
        for k, (layers, tape) in enumerate(zip(self._layers, tapes, strict=True)):
            rows = torch.nonzero(which == k).squeeze(1)
            if rows.numel():
                part = dense.select_rows(tape, rows)
                g = part.output.new_full((rows.numel(), 1), grad_min)
                grad_rows = dense.backward(layers, part, g, param_grads=False, input_cols=cols)
                grad.index_copy_(0, rows, grad_rows.float())
        return q_min, grad
