"""The visual part of an object: its UVs and a PNG texture (MuJoCo reads PNG, not JPEG)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh
from PIL import Image

from asset_convert.atomic import atomic_file


@dataclass(frozen=True)
class Surface:
    """Per-vertex UVs and the texture image of a mesh, or a flat colour where it has none."""

    uv: np.ndarray | None
    image: Image.Image | None
    rgba: tuple[float, float, float, float]


def surface_of(mesh: trimesh.Trimesh, rgba: tuple[float, float, float, float]) -> Surface:
    """The texture of `mesh` when it has UVs and an image; otherwise the flat colour `rgba`."""
    visual = mesh.visual
    if isinstance(visual, trimesh.visual.TextureVisuals) and visual.uv is not None:
        image = getattr(visual.material, "image", None) or getattr(
            visual.material, "baseColorTexture", None
        )
        if image is not None and len(visual.uv) == len(mesh.vertices):
            return Surface(uv=np.asarray(visual.uv, dtype=float), image=image, rgba=(1, 1, 1, 1))
    return Surface(uv=None, image=None, rgba=rgba)


def write_png(image: Image.Image, path: Path) -> None:
    """Save `image` as an RGB(A) PNG at `path` (atomically)."""
    mode = "RGBA" if image.mode in ("RGBA", "LA", "P") else "RGB"
    with atomic_file(path) as stream:
        image.convert(mode).save(stream, format="PNG")
