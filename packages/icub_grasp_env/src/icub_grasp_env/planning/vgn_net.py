"""VGN's network (Breyer et al., CoRL 2020) in plain torch, loading the published weights as is.

A fully convolutional 3D network on a 1 x 40 x 40 x 40 TSDF: an encoder of three stride-2
convolutions (16, 32, 64 filters; kernels 5, 3, 3), a decoder of three convolutions (64, 32, 16;
kernels 3, 3, 5) each followed by nearest-neighbour upsampling (to 10, 20, 40 voxels), and three
5^3 heads: grasp quality (sigmoid), orientation (a unit quaternion, x y z w) and gripper width
(in voxels). The parameter names are those of the published state dict (`vgn_conv.pth` of the
public repository ethz-asl/vgn, BSD 3-Clause, copyright ETHZ ASL), so it loads unchanged.
"""

from __future__ import annotations

from pathlib import Path

import torch
import torch.nn.functional as F
from torch import nn

from icub_grasp_env.errors import WeightsFileError
from icub_grasp_env.planning.upsampled_conv import coarse_kernels, upsampled_conv

RESOLUTION = 40
WEIGHTS_SOURCE = (
    "the public repository ethz-asl/vgn (assets/models/vgn_conv.pth at commit b47ab53, "
    "BSD 3-Clause, ETHZ ASL)"
)


def _conv(cin: int, cout: int, kernel: int, stride: int = 1) -> nn.Conv3d:
    """A 'same'-padded 3D convolution."""
    return nn.Conv3d(cin, cout, kernel, stride=stride, padding=kernel // 2)


class _Encoder(nn.Module):
    """Three stride-2 convolutions with ReLU: 40^3 -> 5^3."""

    def __init__(self) -> None:
        super().__init__()
        self.conv1 = _conv(1, 16, 5, stride=2)
        self.conv2 = _conv(16, 32, 3, stride=2)
        self.conv3 = _conv(32, 64, 3, stride=2)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        for conv in (self.conv1, self.conv2, self.conv3):
            x = F.relu(conv(x))
        return x


class _Decoder(nn.Module):
    """Three convolutions with ReLU, each followed by nearest upsampling: 5^3 -> 40^3."""

    def __init__(self) -> None:
        super().__init__()
        self.conv1 = _conv(64, 64, 3)
        self.conv2 = _conv(64, 32, 3)
        self.conv3 = _conv(32, 16, 5)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        for conv, size in ((self.conv1, 10), (self.conv2, 20), (self.conv3, 40)):
            x = F.interpolate(F.relu(conv(x)), size)
        return x


Outputs = tuple[torch.Tensor, torch.Tensor, torch.Tensor]


class VGNNet(nn.Module):
    """TSDF (B, 1, 40, 40, 40) -> quality (B, 1, ...), quaternion xyzw (B, 4, ...), width.

    `forward` is the published network; `fast_forward` gives the same values with the three
    upsampled convolutions (decoder conv2, conv3 and the heads) run on their coarse grids
    (`upsampled_conv`): about 30 ms instead of 190 ms on one CPU core. Its kernels are derived
    from the parameters on first use, so load the weights before calling it.
    """

    def __init__(self) -> None:
        super().__init__()
        self.encoder = _Encoder()
        self.decoder = _Decoder()
        self.conv_qual = _conv(16, 1, 5)
        self.conv_rot = _conv(16, 4, 5)
        self.conv_width = _conv(16, 1, 5)
        self._coarse: list[tuple[torch.Tensor, torch.Tensor]] | None = None

    def forward(self, tsdf: torch.Tensor) -> Outputs:
        x = self.decoder(self.encoder(tsdf))
        quality = torch.sigmoid(self.conv_qual(x))
        rotation = F.normalize(self.conv_rot(x), dim=1)
        return quality, rotation, self.conv_width(x)

    @torch.no_grad()
    def fast_forward(self, tsdf: torch.Tensor) -> Outputs:
        """`forward`'s outputs, computed with the upsampled convolutions on coarse grids."""
        if self._coarse is None:
            heads = (self.conv_qual, self.conv_rot, self.conv_width)
            head_weight = torch.cat([h.weight for h in heads])
            head_bias = torch.cat([h.bias for h in heads])
            self._coarse = [
                (coarse_kernels(self.decoder.conv2.weight), self.decoder.conv2.bias),
                (coarse_kernels(self.decoder.conv3.weight), self.decoder.conv3.bias),
                (coarse_kernels(head_weight), head_bias),
            ]
        x = F.relu(self.decoder.conv1(self.encoder(tsdf)))
        (k2, b2), (k3, b3), (heads, bias) = self._coarse
        x = F.relu(upsampled_conv(x, k2, b2))
        x = upsampled_conv(F.relu(upsampled_conv(x, k3, b3)), heads, bias)
        return torch.sigmoid(x[:, :1]), F.normalize(x[:, 1:5], dim=1), x[:, 5:]


def _mismatch(expected: dict[str, torch.Tensor], found: dict) -> str | None:
    """The first key of `expected` that `found` lacks or holds in another shape, or an extra key."""
    for key, tensor in expected.items():
        value = found.get(key)
        if not isinstance(value, torch.Tensor):
            return f"{key} missing"
        if value.shape != tensor.shape:
            return f"{key} has shape {tuple(value.shape)}, expected {tuple(tensor.shape)}"
    extra = [key for key in found if key not in expected]
    return f"{extra[0]} unexpected" if extra else None


def load_vgn(path: str | Path) -> VGNNet:
    """The network with the weights of `path`, in eval mode; a one-line error for a bad file."""
    path = Path(path)
    if not path.is_file():
        raise WeightsFileError(
            f"VGN weights {path} not found: download vgn_conv.pth from {WEIGHTS_SOURCE} and pass "
            "its path (vgn_weights=... or ICUB_GRASP_VGN_WEIGHTS)"
        )
    try:
        state = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:
        raise WeightsFileError(
            f"{path} is not a torch state dict ({type(exc).__name__}); VGN's vgn_conv.pth "
            f"comes from {WEIGHTS_SOURCE}"
        ) from None
    net = VGNNet()
    problem = _mismatch(net.state_dict(), state) if isinstance(state, dict) else "not a state dict"
    if problem is not None:
        raise WeightsFileError(
            f"{path} does not hold VGN's ConvNet weights (first mismatching key: {problem}); "
            f"VGN's vgn_conv.pth comes from {WEIGHTS_SOURCE}"
        )
    net.load_state_dict(state)
    return net.eval()
