"""A ViT in plain torch with the parameter names of MVP's checkpoints (timm's VisionTransformer).

MVP ("Real-World Robot Learning with Masked Visual Pre-training") builds on timm; timm needs
torchvision, which breaks beside the CPU torch wheel, so the encoder is re-written here. The feature
is MVP's `extract_feat`: the CLS token after the last block, before the final LayerNorm.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
import torch.nn.functional as F
from torch import nn

from resprect_agent.errors import ConfigError

LAYER_NORM_EPS = 1e-6  # MVP: partial(nn.LayerNorm, eps=1e-6)


@dataclass(frozen=True)
class ViTShape:
    """Architecture numbers of one ViT: width, depth, heads, patch and (square) input size."""

    embed_dim: int
    depth: int
    num_heads: int
    patch_size: int = 16
    img_size: int = 224
    mlp_ratio: int = 4

    @property
    def grid_size(self) -> int:
        """Patches per image side."""
        return self.img_size // self.patch_size

    def __post_init__(self) -> None:
        if self.embed_dim % self.num_heads or self.img_size % self.patch_size:
            raise ConfigError(
                f"invalid ViT shape {self}: embed_dim must divide by num_heads and "
                "img_size by patch_size"
            )


# MVP's model zoo: vit_s16 / vit_b16 / vit_l16 (all with 12, 12 and 16 heads); "-256-" models are
# trained at 256x256, the others at 224x224.
VIT_SHAPES: dict[str, ViTShape] = {
    "vit_s": ViTShape(embed_dim=384, depth=12, num_heads=12),
    "vit_b": ViTShape(embed_dim=768, depth=12, num_heads=12),
    "vit_l": ViTShape(embed_dim=1024, depth=24, num_heads=16, img_size=256),
}


def sincos_pos_embed(embed_dim: int, grid_size: int) -> torch.Tensor:
    """MAE's fixed 2-D sin-cos positional embedding, zero row for the CLS token: (1, 1+N, D)."""
    if embed_dim % 4:
        raise ConfigError(f"sin-cos positional embedding needs embed_dim % 4 == 0, got {embed_dim}")
    omega = 1.0 / 10000 ** (torch.arange(embed_dim // 4, dtype=torch.float64) / (embed_dim / 4))
    coords = torch.arange(grid_size, dtype=torch.float64)
    grid_w, grid_h = torch.meshgrid(coords, coords, indexing="xy")  # row-major patch order

    def embed_1d(pos: torch.Tensor) -> torch.Tensor:
        angles = pos.reshape(-1, 1) * omega
        return torch.cat([angles.sin(), angles.cos()], dim=1)

    table = torch.cat([embed_1d(grid_w), embed_1d(grid_h)], dim=1)
    table = torch.cat([torch.zeros(1, embed_dim, dtype=torch.float64), table], dim=0)
    return table.float().unsqueeze(0)


class PatchEmbed(nn.Module):
    """Non-overlapping patches to tokens by one strided convolution (timm's `patch_embed.proj`)."""

    def __init__(self, shape: ViTShape) -> None:
        super().__init__()
        self.proj = nn.Conv2d(3, shape.embed_dim, shape.patch_size, stride=shape.patch_size)

    def forward(self, images: torch.Tensor) -> torch.Tensor:
        """(B, 3, S, S) -> (B, N, D), patches in row-major order."""
        return self.proj(images).flatten(2).transpose(1, 2)


class Attention(nn.Module):
    """Multi-head self-attention with one fused qkv projection laid out [q | k | v] as in timm."""

    def __init__(self, dim: int, num_heads: int) -> None:
        super().__init__()
        self.num_heads = num_heads
        self.qkv = nn.Linear(dim, dim * 3)
        self.proj = nn.Linear(dim, dim)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """(B, N, D) -> (B, N, D)."""
        batch, tokens, dim = x.shape
        qkv = self.qkv(x).reshape(batch, tokens, 3, self.num_heads, dim // self.num_heads)
        q, k, v = qkv.permute(2, 0, 3, 1, 4).unbind(0)
        out = F.scaled_dot_product_attention(q, k, v)  # softmax(q k^T / sqrt(d_head)) v
        return self.proj(out.transpose(1, 2).reshape(batch, tokens, dim))


class Mlp(nn.Module):
    """Two-layer GELU MLP (timm's `mlp.fc1`, `mlp.fc2`)."""

    def __init__(self, dim: int, hidden: int) -> None:
        super().__init__()
        self.fc1 = nn.Linear(dim, hidden)
        self.act = nn.GELU()
        self.fc2 = nn.Linear(hidden, dim)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """(B, N, D) -> (B, N, D)."""
        return self.fc2(self.act(self.fc1(x)))


class Block(nn.Module):
    """Pre-norm transformer block: x + attn(norm1(x)), then x + mlp(norm2(x))."""

    def __init__(self, shape: ViTShape) -> None:
        super().__init__()
        dim = shape.embed_dim
        self.norm1 = nn.LayerNorm(dim, eps=LAYER_NORM_EPS)
        self.attn = Attention(dim, shape.num_heads)
        self.norm2 = nn.LayerNorm(dim, eps=LAYER_NORM_EPS)
        self.mlp = Mlp(dim, dim * shape.mlp_ratio)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """(B, N, D) -> (B, N, D)."""
        x = x + self.attn(self.norm1(x))
        return x + self.mlp(self.norm2(x))


class VisionTransformer(nn.Module):
    """ViT encoder whose forward is MVP's feature: CLS token after the last block, before the norm.

    The checkpoints' final LayerNorm (`norm.*`) is not applied to the feature, so the model has
    none; the loader ignores those keys.
    """

    def __init__(self, shape: ViTShape) -> None:
        super().__init__()
        self.shape = shape
        dim = shape.embed_dim
        self.patch_embed = PatchEmbed(shape)
        self.cls_token = nn.Parameter(torch.zeros(1, 1, dim))
        self.pos_embed = nn.Parameter(sincos_pos_embed(dim, shape.grid_size), requires_grad=False)
        self.blocks = nn.ModuleList(Block(shape) for _ in range(shape.depth))
        self._init_weights()

    @property
    def out_dim(self) -> int:
        """Feature width D."""
        return self.shape.embed_dim

    def _init_weights(self) -> None:
        """MAE's initialisation from torch's global RNG (seed it for reproducible weights)."""
        nn.init.normal_(self.cls_token, std=0.02)
        proj = self.patch_embed.proj.weight
        nn.init.xavier_uniform_(proj.view(proj.shape[0], -1))
        for module in self.modules():
            if isinstance(module, nn.Linear):
                nn.init.xavier_uniform_(module.weight)
                nn.init.zeros_(module.bias)

    def forward(self, images: torch.Tensor) -> torch.Tensor:
        """Normalised images (B, 3, S, S) -> CLS features (B, D)."""
        size = self.shape.img_size
        if images.shape[-2:] != (size, size):
            raise ValueError(f"ViT expects {size}x{size} images, got {tuple(images.shape[-2:])}")
        tokens = self.patch_embed(images)
        cls = self.cls_token.expand(tokens.shape[0], -1, -1)
        x = torch.cat([cls, tokens], dim=1) + self.pos_embed
        for block in self.blocks:
            x = block(x)
        return x[:, 0]
