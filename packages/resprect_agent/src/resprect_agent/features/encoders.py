"""Frame encoders: uint8 camera frames -> float32 features, frozen, batched, bf16 where supported.

`Encoder` is the interface the Flare wrappers rely on; `FrameEncoder` implements it for any image
network (resize, normalise, run under `torch.inference_mode`); `make_encoder` picks one by name.
"""

from __future__ import annotations

import os
from typing import Protocol, runtime_checkable

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from resprect_agent.errors import ConfigError
from resprect_agent.features.checkpoint import build_mvp_vit, load_mvp_checkpoint
from resprect_agent.features.small_cnn import SMALL_CNN_INPUT_SIZE, SmallConvNet
from resprect_agent.features.vit import VIT_SHAPES, VisionTransformer

IMAGENET_MEAN = (0.485, 0.456, 0.406)
IMAGENET_STD = (0.229, 0.224, 0.225)
ENCODER_NAMES = ("mae", *VIT_SHAPES, "small")  # "mae": ViT size read from the weights file


@runtime_checkable
class Encoder(Protocol):
    """What the Flare wrappers need from an encoder."""

    out_dim: int

    def encode(self, frames: np.ndarray | torch.Tensor) -> torch.Tensor:
        """uint8 RGB frames (B, H, W, 3) -> float32 features (B, out_dim)."""
        ...


def bf16_supported(device: torch.device) -> bool:
    """Whether bf16 autocast is available on `device` (CPU: always; CUDA: on Ampere and newer)."""
    if device.type == "cpu":
        return True
    return device.type == "cuda" and torch.cuda.is_bf16_supported()


class FrameEncoder:
    """A frozen image network behind the `Encoder` interface: resize, normalise, encode."""

    def __init__(
        self,
        network: nn.Module,
        *,
        out_dim: int,
        input_size: int,
        mean: tuple[float, float, float],
        std: tuple[float, float, float],
        device: str | torch.device = "cpu",
        bf16: bool = True,
    ) -> None:
        self.device = torch.device(device)
        self.network = network.to(self.device).eval().requires_grad_(False)
        self.out_dim = out_dim
        self.input_size = input_size
        self.bf16 = bf16 and bf16_supported(self.device)
        self._mean = torch.tensor(mean, device=self.device).view(1, 3, 1, 1)
        self._std = torch.tensor(std, device=self.device).view(1, 3, 1, 1)

    def preprocess(self, frames: np.ndarray | torch.Tensor) -> torch.Tensor:
        """uint8 (B, H, W, 3) -> normalised float (B, 3, S, S) on the encoder's device."""
        images = torch.as_tensor(frames)
        if images.dtype != torch.uint8 or images.ndim != 4 or images.shape[-1] != 3:
            raise ConfigError(
                f"encoder expects uint8 RGB frames shaped (B, H, W, 3), got {images.dtype} "
                f"{tuple(images.shape)}; add a batch axis for a single frame"
            )
        images = images.to(self.device).permute(0, 3, 1, 2).float().div_(255.0)
        size = (self.input_size, self.input_size)
        if images.shape[-2:] != size:
            images = F.interpolate(images, size=size, mode="bilinear", antialias=True)
        return (images - self._mean) / self._std

    def encode(self, frames: np.ndarray | torch.Tensor) -> torch.Tensor:
        """uint8 RGB frames (B, H, W, 3) -> float32 features (B, out_dim) on the device."""
        with (
            torch.inference_mode(),
            torch.autocast(self.device.type, dtype=torch.bfloat16, enabled=self.bf16),
        ):
            return self.network(self.preprocess(frames)).float()


def mae_encoder(
    weights: str | os.PathLike[str],
    *,
    shape: str | None = None,
    device: str | torch.device = "cpu",
    bf16: bool = True,
) -> FrameEncoder:
    """MVP's MAE ViT from a weights file; `shape` ("vit_s", "vit_b", "vit_l") or read from it."""
    if shape is None:
        vit = build_mvp_vit(weights)
    else:
        vit = load_mvp_checkpoint(weights, VisionTransformer(VIT_SHAPES[shape]))
    return vit_encoder(vit, device=device, bf16=bf16)


def vit_encoder(
    vit: VisionTransformer, *, device: str | torch.device = "cpu", bf16: bool = True
) -> FrameEncoder:
    """A ViT (loaded or random) as an encoder with MVP's preprocessing."""
    return FrameEncoder(
        vit,
        out_dim=vit.out_dim,
        input_size=vit.shape.img_size,
        mean=IMAGENET_MEAN,
        std=IMAGENET_STD,
        device=device,
        bf16=bf16,
    )


def small_encoder(*, device: str | torch.device = "cpu", bf16: bool = True) -> FrameEncoder:
    """The weight-free seeded conv encoder (256-D, 64x64 input)."""
    net = SmallConvNet()
    return FrameEncoder(
        net,
        out_dim=net.out_dim,
        input_size=SMALL_CNN_INPUT_SIZE,
        mean=(0.5, 0.5, 0.5),
        std=(0.5, 0.5, 0.5),
        device=device,
        bf16=bf16,
    )


def make_encoder(
    name: str,
    *,
    weights: str | os.PathLike[str] | None = None,
    device: str | torch.device = "cpu",
    bf16: bool = True,
) -> FrameEncoder:
    """The encoder called `name`: "mae" (size from the file), "vit_s"/"vit_b"/"vit_l", "small".

    `bf16=True` runs under bf16 autocast where the device supports it (features are returned as
    float32 either way); `bf16=False` gives MVP's exact fp32 features.
    """
    if name not in ENCODER_NAMES:
        raise ConfigError(f"unknown encoder {name!r}: choose one of {', '.join(ENCODER_NAMES)}")
    if name == "small":
        if weights is not None:
            raise ConfigError(
                "encoder 'small' has fixed seeded weights and takes no weights file; "
                "drop --weights or use --features mae"
            )
        return small_encoder(device=device, bf16=bf16)
    if weights is None:
        raise ConfigError(
            f"encoder {name!r} needs a weights file: pass --weights FILE (an MVP checkpoint "
            "such as vitl-256-mae-egosoup.pth), or use --features small, which needs none"
        )
    return mae_encoder(weights, shape=None if name == "mae" else name, device=device, bf16=bf16)
