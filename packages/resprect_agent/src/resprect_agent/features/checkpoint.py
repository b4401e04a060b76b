"""Read MVP checkpoints (`torch.save({"model": state_dict})`) into our ViT, with one-line errors.

Only the keys our model holds are required; the rest of an MVP/MAE file (final `norm.*`, a head, a
decoder, a mask token) is ignored, as MVP itself loads with `strict=False`. No download code: the
weights are a file the user gives.
"""

from __future__ import annotations

import argparse
import math
import os
import re
from collections.abc import Mapping
from pathlib import Path

import torch
from asset_convert.atomic import atomic_file

from resprect_agent.errors import CheckpointError
from resprect_agent.features.vit import VIT_SHAPES, VisionTransformer, ViTShape

StateDict = Mapping[str, torch.Tensor]

_BLOCK_KEY = re.compile(r"^blocks\.(\d+)\.")


def read_mvp_state_dict(path: str | os.PathLike[str]) -> StateDict:
    """The ViT state dict of an MVP checkpoint file (under "model", or a bare state dict)."""
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(
            f"MVP checkpoint {path} not found: pass the path of the downloaded weights file "
            "(e.g. vitl-256-mae-egosoup.pth), or use the weight-free encoder 'small'"
        )
    try:
        with torch.serialization.safe_globals([argparse.Namespace]):  # MAE files store their args
            content = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:
        reason = (str(exc).strip().splitlines() or [type(exc).__name__])[0].split(". ")[0]
        raise CheckpointError(
            f"MVP checkpoint {path} is unreadable ({reason}): the file is truncated or not a "
            "torch.save file; download it again"
        ) from exc
    state = content.get("model", content) if isinstance(content, Mapping) else None
    if not isinstance(state, Mapping) or not all(
        isinstance(v, torch.Tensor) for v in state.values()
    ):
        raise CheckpointError(
            f"MVP checkpoint {path} holds no state dict under 'model': expected the layout "
            "torch.save({'model': vit.state_dict()}) of MVP's released weights"
        )
    return state


def _require(state: StateDict, key: str, path: Path) -> torch.Tensor:
    """state[key], or the error naming the file and the missing key."""
    if key not in state:
        raise CheckpointError(
            f"MVP checkpoint {path} lacks key '{key}' (first missing key): it is not an MVP ViT "
            "checkpoint (MVP files hold timm names such as cls_token, blocks.0.attn.qkv.weight)"
        )
    return state[key]


def vit_shape_of(state: StateDict, path: str | os.PathLike[str]) -> ViTShape:
    """The ViT shape a checkpoint was saved from: width, depth, patch and input size from tensors.

    The head count is not stored in a state dict: MVP's widths (384, 768, 1024) use MVP's counts,
    any other width uses one head per 64 channels (the ViT convention).
    """
    path = Path(path)
    embed_dim = _require(state, "cls_token", path).shape[-1]
    patch_size = _require(state, "patch_embed.proj.weight", path).shape[-1]
    num_patches = _require(state, "pos_embed", path).shape[1] - 1
    grid = math.isqrt(num_patches)
    if grid * grid != num_patches:
        raise CheckpointError(
            f"MVP checkpoint {path}: pos_embed holds {num_patches} patch positions, not a square "
            "grid; the file is not an MVP ViT checkpoint"
        )
    depth = 1 + max((int(m.group(1)) for k in state if (m := _BLOCK_KEY.match(k))), default=-1)
    if depth == 0:
        raise CheckpointError(
            f"MVP checkpoint {path} lacks key 'blocks.0.norm1.weight' (no blocks)"
        )
    mvp_heads = {shape.embed_dim: shape.num_heads for shape in VIT_SHAPES.values()}
    return ViTShape(
        embed_dim=embed_dim,
        depth=depth,
        num_heads=mvp_heads.get(embed_dim, max(1, embed_dim // 64)),
        patch_size=patch_size,
        img_size=grid * patch_size,
    )


def load_state_into(
    model: VisionTransformer, state: StateDict, path: str | os.PathLike[str]
) -> VisionTransformer:
    """Copy `state` into `model`; error naming the file and the first missing or misshapen key."""
    path = Path(path)
    for key, expected in model.state_dict().items():
        found = _require(state, key, path)
        if found.shape != expected.shape:
            raise CheckpointError(
                f"MVP checkpoint {path} does not fit the model: key '{key}' has shape "
                f"{tuple(found.shape)}, the {_describe(model.shape)} expects "
                f"{tuple(expected.shape)}; "
                "use encoder 'mae' to take the size from the file"
            )
    model.load_state_dict({key: state[key] for key in model.state_dict()}, strict=True)
    return model


def load_mvp_checkpoint(
    path: str | os.PathLike[str], model: VisionTransformer
) -> VisionTransformer:
    """Load an MVP checkpoint file into an existing ViT (shapes must match); returns the model."""
    return load_state_into(model, read_mvp_state_dict(path), path)


def build_mvp_vit(path: str | os.PathLike[str]) -> VisionTransformer:
    """A ViT of the checkpoint's own shape with the checkpoint's weights (file read once)."""
    state = read_mvp_state_dict(path)
    return load_state_into(VisionTransformer(vit_shape_of(state, path)), state, path)


def save_mvp_checkpoint(model: VisionTransformer, path: str | os.PathLike[str]) -> Path:
    """Write `model` in MVP's layout {"model": state_dict}, atomically (temp file, then rename)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_file(path) as stream:
        torch.save({"model": model.state_dict()}, stream)
    return path


def _describe(shape: ViTShape) -> str:
    """Short name of a ViT shape, for messages."""
    return (
        f"ViT of width {shape.embed_dim}, depth {shape.depth}, "
        f"{shape.img_size}x{shape.img_size} input"
    )
