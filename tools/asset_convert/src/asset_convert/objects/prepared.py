"""What every source kind hands to the pipeline: a named mesh with its known facts."""

from __future__ import annotations

from dataclasses import dataclass

import trimesh


@dataclass
class PreparedObject:
    """A loaded source object, before frame alignment, decomposition and writing."""

    name: str
    object_id: str
    source: str  # "scan", "mso", "mesh", "proxy", "procedural"
    mesh: trimesh.Trimesh  # visual mesh (metres), UVs and texture where it has them
    mass: float | None = None  # kg; None: density x volume
    parts: list[trimesh.Trimesh] | None = None  # given convex collision parts (MSO), same frame
    origin: str = ""  # where it came from, for the record
    rgba: tuple[float, float, float, float] = (0.7, 0.7, 0.7, 1.0)  # colour where untextured
    graspable_up: str = "z"  # object-frame axis standing vertical in the first resting pose
