"""The SAC networks: a squashed Gaussian actor and twin Q critics, ReLU MLPs of any sizes."""

from __future__ import annotations

import itertools
import math

import torch
from torch import nn

LOG_STD_MIN, LOG_STD_MAX = -5.0, 2.0


def mlp(in_dim: int, hidden_sizes: tuple[int, ...], out_dim: int) -> nn.Sequential:
    """Linear layers with ReLU between them; no activation on the output."""
    sizes = (in_dim, *hidden_sizes)
    layers: list[nn.Module] = []
    for a, b in itertools.pairwise(sizes):
        layers += [nn.Linear(a, b), nn.ReLU()]
    layers.append(nn.Linear(sizes[-1], out_dim))
    return nn.Sequential(*layers)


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

    def forward(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """(sampled action, its log-probability, deterministic action) for a batch."""
        h = torch.relu(self.trunk(obs))
        mean = self.mean(h).float()
        log_std = torch.tanh(self.log_std(h).float())
        log_std = LOG_STD_MIN + 0.5 * (LOG_STD_MAX - LOG_STD_MIN) * (log_std + 1)
        std = log_std.exp()
        u = mean + std * torch.randn_like(mean)
        y = torch.tanh(u)
        gauss = -0.5 * ((u - mean) / std) ** 2 - log_std - 0.5 * math.log(2 * math.pi)
        log_prob = (gauss - torch.log(self.scale * (1 - y.pow(2)) + 1e-6)).sum(-1)
        return y * self.scale + self.bias, log_prob, torch.tanh(mean) * self.scale + self.bias


class TwinCritic(nn.Module):
    """Twin Q networks on (critic observation, critic action); one module, one optimiser.

    Separate MLPs rather than a stacked batched-matmul ensemble: on CPU, two matrix products
    beat one batched product of the same size (benchmarks/sac_speed.py).
    """

    def __init__(self, in_dim: int, hidden: tuple[int, ...], n: int = 2) -> None:
        super().__init__()
        self.members = nn.ModuleList(mlp(in_dim, hidden, 1) for _ in range(n))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """Q-values of shape (n, B) for inputs of shape (B, in_dim)."""
        return torch.stack([q(x).squeeze(-1) for q in self.members]).float()
