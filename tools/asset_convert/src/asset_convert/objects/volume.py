"""The volume an object's collision parts are compared with: exact if watertight, else voxels."""

from __future__ import annotations

import numpy as np
import trimesh

VOXELS_ACROSS = 64  # voxel estimate resolution along the longest side


def merged(mesh: trimesh.Trimesh) -> trimesh.Trimesh:
    """A geometry-only copy with UV seams welded, so that a closed scan reads as watertight."""
    solid = trimesh.Trimesh(mesh.vertices.copy(), mesh.faces.copy(), process=True)
    solid.merge_vertices()
    trimesh.repair.fix_normals(solid)
    return solid


def object_volume(solid: trimesh.Trimesh) -> float:
    """The mesh's own volume where it is watertight, else a filled-voxel estimate (m^3)."""
    if solid.is_watertight:
        return float(abs(solid.volume))
    pitch = float(np.ptp(solid.vertices, axis=0).max()) / VOXELS_ACROSS
    return float(solid.voxelized(pitch).fill().volume)


def parts_volume(parts: list[trimesh.Trimesh]) -> float:
    """The sum of the convex parts' volumes (m^3), as the issue defines the collision volume."""
    return float(sum(abs(part.volume) for part in parts))
