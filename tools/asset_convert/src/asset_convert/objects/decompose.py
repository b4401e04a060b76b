"""Collision geometry: CoACD convex decomposition, with the cost knobs as one options record."""

from __future__ import annotations

from dataclasses import dataclass

import coacd
import numpy as np
import trimesh


@dataclass(frozen=True)
class CollisionOptions:
    """CoACD settings; defaults chosen on the seven YCB scans (see benchmarks/convert_speed.py)."""

    threshold: float = 0.1  # concavity allowed per part; lower = more, tighter parts, slower
    max_parts: int = 8  # cap on convex parts (CoACD merges beyond it)
    resolution: int = 30  # CoACD manifold pre-processing voxel resolution
    seed: int = 0


def decompose(solid: trimesh.Trimesh, options: CollisionOptions) -> list[trimesh.Trimesh]:
    """Convex parts covering `solid`; a convex input is its own single part (CoACD not needed)."""
    if solid.is_watertight and solid.is_convex:
        return [solid.convex_hull]
    coacd.set_log_level("error")
    parts = coacd.run_coacd(
        coacd.Mesh(np.asarray(solid.vertices), np.asarray(solid.faces)),
        threshold=options.threshold,
        max_convex_hull=options.max_parts,
        preprocess_resolution=options.resolution,
        seed=options.seed,
    )
    return [trimesh.Trimesh(v, f).convex_hull for v, f in parts]
