"""The SAC networks: a squashed Gaussian actor and twin Q critics, ReLU MLPs of any sizes."""

from __future__ import annotations

import itertools
import math

import torch
from torch import nn

LOG_STD_MIN, LOG_STD_MAX = -5.0, 2.0
_LOG_STD_MID, _LOG_STD_HALF_RANGE = (LOG_STD_MAX + LOG_STD_MIN) / 2, (LOG_STD_MAX - LOG_STD_MIN) / 2
_HALF_LOG_2PI = 0.5 * math.log(2 * math.pi)


def mlp(in_dim: int, hidden_sizes: tuple[int, ...], out_dim: int) -> nn.Sequential:
    """Linear layers with in-place ReLU between them; no activation on the output."""
    sizes = (in_dim, *hidden_sizes)
    layers: list[nn.Module] = []
    for a, b in itertools.pairwise(sizes):
        layers += [nn.Linear(a, b), nn.ReLU(inplace=True)]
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
        mean, log_std = self._gaussian(obs)
        action, log_prob = self._squashed_sample(mean, log_std)
        return action, log_prob, torch.tanh(mean) * self.scale + self.bias

    def sample(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(sampled action, its log-probability): ``forward`` without the deterministic action."""
        return self._squashed_sample(*self._gaussian(obs))

    def _gaussian(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Mean and log standard deviation (squashed into its bounds) of the Gaussian."""
        h = torch.relu_(self.trunk(obs))
        mean = self.mean(h).float()
        log_std = torch.tanh(self.log_std(h).float())
        return mean, log_std.mul(_LOG_STD_HALF_RANGE).add_(_LOG_STD_MID)

    def _squashed_sample(
        self, mean: torch.Tensor, log_std: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """A reparameterised sample squashed by tanh and scaled, with its log-probability."""
        noise = torch.randn_like(mean)
        y = torch.tanh(torch.addcmul(mean, log_std.exp(), noise))
        # the Gaussian's log-density at mean + std * noise, (u - mean) / std being the noise
        log_gauss = -0.5 * noise.square() - log_std
        log_det = torch.log(self.scale * (1 - y.square()) + 1e-6)
        log_prob = (log_gauss - log_det).sum(-1) - _HALF_LOG_2PI * mean.shape[-1]
        return torch.addcmul(self.bias, y, self.scale), log_prob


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
