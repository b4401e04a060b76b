"""A small convolutional encoder with fixed, seeded random weights: pixel mode with no weights file.

Random ReLU convolutions followed by average pooling are a fixed random projection of the image
that keeps coarse spatial layout; it lets the pixel pipeline run out of the box (tests, smoke runs).
"""

from __future__ import annotations

import itertools

import torch
from torch import nn

SMALL_CNN_SEED = 0
SMALL_CNN_INPUT_SIZE = 64
_CHANNELS = (3, 16, 32, 64)
_POOL = 2  # output grid per side: out_dim = 64 * 2 * 2 = 256


class SmallConvNet(nn.Module):
    """Three stride-2 ReLU convolutions and a 2x2 average pool: (B, 3, 64, 64) -> (B, 256)."""

    def __init__(self, seed: int = SMALL_CNN_SEED) -> None:
        super().__init__()
        layers: list[nn.Module] = []
        for c_in, c_out in itertools.pairwise(_CHANNELS):
            layers += [nn.Conv2d(c_in, c_out, kernel_size=4, stride=2, padding=1), nn.ReLU()]
        self.features = nn.Sequential(*layers, nn.AdaptiveAvgPool2d(_POOL), nn.Flatten())
        generator = torch.Generator().manual_seed(seed)  # same weights on every run and device
        for module in self.modules():
            if isinstance(module, nn.Conv2d):
                nn.init.kaiming_uniform_(module.weight, nonlinearity="relu", generator=generator)
                nn.init.zeros_(module.bias)
        self.requires_grad_(False)

    @property
    def out_dim(self) -> int:
        """Feature width D."""
        return _CHANNELS[-1] * _POOL * _POOL

    def forward(self, images: torch.Tensor) -> torch.Tensor:
        """Normalised images (B, 3, 64, 64) -> features (B, 256)."""
        return self.features(images)
