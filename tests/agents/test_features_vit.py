"""The ViT and the MVP checkpoint loader: same features after save and load, clear errors."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
import torch
from resprect_agent.errors import CheckpointError
from resprect_agent.features import (
    VIT_SHAPES,
    VisionTransformer,
    ViTShape,
    build_mvp_vit,
    load_mvp_checkpoint,
    save_mvp_checkpoint,
)
from resprect_agent.features.checkpoint import vit_shape_of

TINY = ViTShape(embed_dim=128, depth=2, num_heads=2, patch_size=16, img_size=64)


def tiny_vit(seed: int) -> VisionTransformer:
    """A small ViT with seeded random weights."""
    torch.manual_seed(seed)
    return VisionTransformer(TINY).eval()


def save_in_mvp_layout(model: VisionTransformer, path: Path) -> Path:
    """torch.save({"model": ...}) with the extra keys MVP files hold (final norm, a head)."""
    state = dict(model.state_dict())
    state["norm.weight"] = torch.ones(model.out_dim)
    state["norm.bias"] = torch.zeros(model.out_dim)
    state["head.weight"] = torch.zeros(10, model.out_dim)
    torch.save({"model": state, "epoch": 3}, path)
    return path


def images(batch: int = 3, size: int = 64) -> torch.Tensor:
    """Seeded normalised-looking images (B, 3, S, S)."""
    return torch.randn(batch, 3, size, size, generator=torch.Generator().manual_seed(1))


def reference_features(model: VisionTransformer, x: torch.Tensor) -> torch.Tensor:
    """MVP's extract_feat op by op (explicit heads, softmax, erf GELU), no final norm."""
    state = model.state_dict()
    shape = model.shape
    head_dim = shape.embed_dim // shape.num_heads

    def layer_norm(t: torch.Tensor, prefix: str) -> torch.Tensor:
        mean = t.mean(-1, keepdim=True)
        var = t.var(-1, keepdim=True, unbiased=False)
        normed = (t - mean) / torch.sqrt(var + 1e-6)
        return normed * state[f"{prefix}.weight"] + state[f"{prefix}.bias"]

    def linear(t: torch.Tensor, prefix: str) -> torch.Tensor:
        return t @ state[f"{prefix}.weight"].T + state[f"{prefix}.bias"]

    p = shape.patch_size
    patches = x.unfold(2, p, p).unfold(3, p, p)  # B, 3, gh, gw, p, p
    patches = patches.permute(0, 2, 3, 1, 4, 5).reshape(x.shape[0], -1, 3 * p * p)
    w = state["patch_embed.proj.weight"].reshape(shape.embed_dim, -1)
    tokens = patches @ w.T + state["patch_embed.proj.bias"]
    cls = state["cls_token"].expand(x.shape[0], -1, -1)
    h = torch.cat([cls, tokens], dim=1) + state["pos_embed"]
    for i in range(shape.depth):
        b = f"blocks.{i}"
        qkv = linear(layer_norm(h, f"{b}.norm1"), f"{b}.attn.qkv")
        q, k, v = qkv.split(shape.embed_dim, dim=-1)
        heads = []
        for j in range(shape.num_heads):
            cols = slice(j * head_dim, (j + 1) * head_dim)
            scores = q[..., cols] @ k[..., cols].transpose(1, 2) / math.sqrt(head_dim)
            heads.append(scores.softmax(-1) @ v[..., cols])
        h = h + linear(torch.cat(heads, dim=-1), f"{b}.attn.proj")
        hidden = linear(layer_norm(h, f"{b}.norm2"), f"{b}.mlp.fc1")
        hidden = 0.5 * hidden * (1 + torch.erf(hidden / math.sqrt(2)))
        h = h + linear(hidden, f"{b}.mlp.fc2")
    return h[:, 0]


def test_forward_is_mvp_cls_feature_before_final_norm() -> None:
    model = tiny_vit(seed=0)
    x = images()
    with torch.no_grad():
        torch.testing.assert_close(model(x), reference_features(model, x), atol=1e-5, rtol=1e-5)


def test_loaded_checkpoint_gives_the_saved_model_features(tmp_path: Path) -> None:
    saved = tiny_vit(seed=0)
    path = save_in_mvp_layout(saved, tmp_path / "tiny-mae.pth")
    fresh = tiny_vit(seed=1)
    x = images()
    with torch.no_grad():
        expected = saved(x)
        assert (fresh(x) - expected).abs().max() > 1e-2  # a different model before loading
        loaded = load_mvp_checkpoint(path, fresh)
        assert (loaded(x) - expected).abs().max() <= 1e-6
        inferred = build_mvp_vit(path)
        assert inferred.shape == TINY
        assert (inferred(x) - expected).abs().max() <= 1e-6


def test_save_mvp_checkpoint_writes_mvp_layout_atomically(tmp_path: Path) -> None:
    model = tiny_vit(seed=0)
    path = save_mvp_checkpoint(model, tmp_path / "sub" / "w.pth")
    content = torch.load(path, weights_only=True)
    assert set(content) == {"model"}
    assert set(content["model"]) == set(model.state_dict())
    assert [p.name for p in path.parent.iterdir()] == ["w.pth"]  # no temp file left


def test_small_checkpoint_into_vit_l_names_file_and_first_mismatching_key(tmp_path: Path) -> None:
    path = save_in_mvp_layout(tiny_vit(seed=0), tmp_path / "tiny-mae.pth")
    with torch.device("meta"):  # ViT-L's shapes without its 1.2 GB of weights
        vit_l = VisionTransformer(VIT_SHAPES["vit_l"])
    with pytest.raises(CheckpointError) as caught:
        load_mvp_checkpoint(path, vit_l)
    message = str(caught.value)
    assert str(path) in message
    assert "'cls_token'" in message and "(1, 1, 128)" in message and "(1, 1, 1024)" in message
    assert "\n" not in message


def test_missing_key_is_named(tmp_path: Path) -> None:
    model = tiny_vit(seed=0)
    state = dict(model.state_dict())
    del state["blocks.1.mlp.fc2.bias"]
    path = tmp_path / "holed.pth"
    torch.save({"model": state}, path)
    with pytest.raises(CheckpointError, match=r"lacks key 'blocks\.1\.mlp\.fc2\.bias'"):
        load_mvp_checkpoint(path, tiny_vit(seed=1))


def test_missing_and_truncated_files_are_one_line_errors(tmp_path: Path) -> None:
    missing = tmp_path / "nowhere.pth"
    with pytest.raises(CheckpointError, match="not found") as caught:
        build_mvp_vit(missing)
    assert str(missing) in str(caught.value)

    whole = save_in_mvp_layout(tiny_vit(seed=0), tmp_path / "whole.pth").read_bytes()
    truncated = tmp_path / "truncated.pth"
    truncated.write_bytes(whole[: len(whole) // 2])
    with pytest.raises(CheckpointError, match="truncated") as caught:
        load_mvp_checkpoint(truncated, tiny_vit(seed=1))
    assert str(truncated) in str(caught.value) and "\n" not in str(caught.value)


def test_file_without_state_dict_is_rejected(tmp_path: Path) -> None:
    path = tmp_path / "not-a-model.pth"
    torch.save({"model": [1, 2, 3]}, path)
    with pytest.raises(CheckpointError, match="no state dict under 'model'"):
        build_mvp_vit(path)


@pytest.mark.parametrize("name", sorted(VIT_SHAPES))
def test_mvp_shapes_are_read_back_from_their_state_dicts(name: str) -> None:
    with torch.device("meta"):
        state = VisionTransformer(VIT_SHAPES[name]).state_dict()
    assert vit_shape_of(state, f"{name}.pth") == VIT_SHAPES[name]
