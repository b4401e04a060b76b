"""A 3D convolution of a nearest-upsampled (x2) volume, computed on the coarse grid.

conv(upsample(x)) with an odd kernel and 'same' zero padding equals, for each of the 8 output
parities (a, b, c) in {0, 1}^3, a 3^3 convolution of x itself: the kernel taps that fall into the
same coarse voxel are summed. The 8 results interleave into the fine grid. Exact (up to float
rounding), and a 5^3 kernel does 27 multiply-adds per output instead of 125: VGN's two last
layers, 5^3 kernels at 20^3 and 40^3 on upsampled inputs, were 90 % of its CPU time.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F


def _tap_matrix(kernel: int, parity: int) -> torch.Tensor:
    """(3, kernel): 1 where fine tap t of an output of this parity reads coarse offset -1, 0, 1."""
    radius = kernel // 2
    matrix = torch.zeros(3, kernel)
    for t in range(-radius, radius + 1):
        offset = (parity + t) // 2  # floor: the coarse voxel of fine index 2i + parity + t
        matrix[offset + 1, t + radius] = 1.0
    return matrix


def coarse_kernels(weight: torch.Tensor) -> torch.Tensor:
    """(8 * out, in, 3, 3, 3) kernels from a (out, in, k, k, k) one, parities major (a, b, c)."""
    kernel = weight.shape[-1]
    if kernel % 2 == 0 or kernel > 5 or weight.shape[-3:] != (kernel,) * 3:
        raise ValueError(f"need a cubic odd kernel of at most 5, got {tuple(weight.shape)}")
    taps = [_tap_matrix(kernel, p).to(weight) for p in (0, 1)]
    kernels = [
        torch.einsum("oixyz,ax,by,cz->oiabc", weight, taps[a], taps[b], taps[c])
        for a in (0, 1)
        for b in (0, 1)
        for c in (0, 1)
    ]
    return torch.cat(kernels, dim=0)


def upsampled_conv(x: torch.Tensor, kernels: torch.Tensor, bias: torch.Tensor) -> torch.Tensor:
    """conv3d(interpolate(x, 2 * size), weight, bias, padding=k // 2), from `coarse_kernels`."""
    batch, _, d, h, w = x.shape
    out = bias.shape[0]
    y = F.conv3d(x, kernels, bias.repeat(8), padding=1)  # (B, 8 * out, d, h, w)
    y = y.view(batch, 2, 2, 2, out, d, h, w).permute(0, 4, 5, 1, 6, 2, 7, 3)
    return y.reshape(batch, out, 2 * d, 2 * h, 2 * w)
