"""What the env gets for an object: its MJCF file and the facts it needs to place it."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


@dataclass(frozen=True)
class ObjectAsset:
    """An object ready to attach: MJCF with one body `object` (no joint), mass, size, rest poses."""

    name: str
    mjcf_path: Path
    mass: float  # kg
    size: np.ndarray  # (3,) m, extents in the object frame (x footprint, y depth, z height)
    # wxyz body orientations resting on a table: the graspable configuration first where stable
    # (as modelled, z up, or the YCB table's `graspable_up`), then by likelihood; the body origin
    # is the centre of mass
    resting_poses: list[np.ndarray]
    source: str  # "scan", "proxy", "procedural", "mso", "mesh", "file"
    object_id: str = ""
    # m, height of the body origin above the table top in each resting pose
    resting_heights: list[float] = field(default_factory=list)

    @classmethod
    def from_entry(cls, library: Path, entry: dict) -> ObjectAsset:
        """The asset described by a manifest entry of `library`."""
        poses = entry["resting_poses"]
        return cls(
            name=entry["name"],
            mjcf_path=Path(library) / entry["mjcf"],
            mass=float(entry["mass"]),
            size=np.asarray(entry["dimensions"], dtype=float),
            resting_poses=[np.asarray(p["quat"], dtype=float) for p in poses],
            source=entry["source"],
            object_id=entry["id"],
            resting_heights=[float(p["height"]) for p in poses],
        )
