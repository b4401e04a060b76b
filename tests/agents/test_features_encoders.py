"""Encoders by name: the weight-free CNN, the MAE ViT from a file, preprocessing and bf16."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch
from resprect_agent.errors import CheckpointError, ConfigError
from resprect_agent.features import (
    Encoder,
    VisionTransformer,
    ViTShape,
    make_encoder,
    save_mvp_checkpoint,
)

TINY = ViTShape(embed_dim=128, depth=2, num_heads=2, patch_size=16, img_size=64)
IMAGENET_MEAN = torch.tensor([0.485, 0.456, 0.406]).view(1, 3, 1, 1)
IMAGENET_STD = torch.tensor([0.229, 0.224, 0.225]).view(1, 3, 1, 1)


def frames(batch: int, height: int, width: int, seed: int = 0) -> np.ndarray:
    """Seeded random uint8 RGB frames (B, H, W, 3)."""
    return np.random.default_rng(seed).integers(0, 256, (batch, height, width, 3), dtype=np.uint8)


@pytest.fixture
def tiny_weights(tmp_path: Path) -> tuple[VisionTransformer, Path]:
    """A tiny random ViT and its MVP-layout weights file."""
    torch.manual_seed(0)
    model = VisionTransformer(TINY).eval()
    return model, save_mvp_checkpoint(model, tmp_path / "tiny-mae.pth")


def test_small_encoder_is_seeded_and_needs_no_weights() -> None:
    first, second = make_encoder("small", bf16=False), make_encoder("small", bf16=False)
    assert isinstance(first, Encoder) and first.out_dim == 256
    batch = frames(4, 48, 80)
    features = first.encode(batch)
    assert features.shape == (4, 256) and features.dtype == torch.float32
    torch.testing.assert_close(features, second.encode(batch), rtol=0, atol=0)
    assert (features[0] - features[1]).abs().max() > 1e-3  # different frames, different features


def test_mae_encoder_is_mvp_preprocessing_then_vit(tiny_weights) -> None:
    model, path = tiny_weights
    encoder = make_encoder("mae", weights=path, bf16=False)
    assert encoder.out_dim == 128 and encoder.input_size == 64
    batch = frames(2, 64, 64)
    images = torch.as_tensor(batch).permute(0, 3, 1, 2).float() / 255
    with torch.no_grad():
        expected = model((images - IMAGENET_MEAN) / IMAGENET_STD)
    assert (encoder.encode(batch) - expected).abs().max() <= 1e-6


def smooth_frame(size: int) -> np.ndarray:
    """One slowly varying RGB image sampled at size x size pixel centres (1, S, S, 3)."""
    centres = (np.arange(size) + 0.5) / size
    u, v = np.meshgrid(centres, centres)
    channels = [np.sin(2 * np.pi * u), np.cos(2 * np.pi * v), np.sin(2 * np.pi * (u + v))]
    return (127.5 + 100 * np.stack(channels, axis=-1)).round().astype(np.uint8)[None]


def test_frames_of_other_sizes_are_resized_to_the_input_size(tiny_weights) -> None:
    _, path = tiny_weights
    encoder = make_encoder("mae", weights=path, bf16=False)
    native = encoder.preprocess(smooth_frame(64))
    resized = encoder.preprocess(smooth_frame(160))
    assert resized.shape == native.shape == (1, 3, 64, 64)
    assert (resized - native).abs().max() < 0.1  # a few grey levels after normalisation
    assert encoder.encode(smooth_frame(160)).shape == (1, 128)


@pytest.mark.parametrize("name", ["small", "mae"])
def test_bf16_autocast_stays_close_to_fp32(name: str, tiny_weights) -> None:
    weights = None if name == "small" else tiny_weights[1]
    fp32 = make_encoder(name, weights=weights, bf16=False)
    bf16 = make_encoder(name, weights=weights, bf16=True)
    assert bf16.bf16 and not fp32.bf16
    batch = frames(2, 64, 64)
    exact, approx = fp32.encode(batch), bf16.encode(batch)
    assert approx.dtype == torch.float32
    assert 0 < (approx - exact).norm() / exact.norm() < 0.05


def test_named_shape_must_match_the_file(tiny_weights) -> None:
    _, path = tiny_weights
    with pytest.raises(CheckpointError, match=r"tiny-mae\.pth.*'cls_token'"):
        make_encoder("vit_s", weights=path)


@pytest.mark.parametrize(
    ("name", "weights", "message"),
    [
        ("clip", None, "unknown encoder 'clip': choose one of mae, vit_s, vit_b, vit_l, small"),
        ("mae", None, "needs a weights file: pass --weights FILE"),
        ("small", "w.pth", "takes no weights file"),
    ],
)
def test_bad_encoder_choice_is_a_clear_error(name: str, weights: str | None, message: str) -> None:
    with pytest.raises(ConfigError, match=message):
        make_encoder(name, weights=weights)


def test_non_uint8_frames_are_rejected() -> None:
    encoder = make_encoder("small")
    with pytest.raises(ConfigError, match=r"uint8 RGB frames shaped \(B, H, W, 3\)"):
        encoder.encode(np.zeros((2, 8, 8, 3), dtype=np.float32))
    with pytest.raises(ConfigError, match="add a batch axis"):
        encoder.encode(np.zeros((8, 8, 3), dtype=np.uint8))
