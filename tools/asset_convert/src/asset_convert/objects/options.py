"""Conversion options shared by every source kind, and their hash for the no-op check."""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass, field

from asset_convert.objects.decompose import CollisionOptions

PIPELINE_VERSION = 1  # bump when the conversion output changes for the same inputs


@dataclass(frozen=True)
class ConvertOptions:
    """How objects are converted; part of the key that decides whether re-conversion is a no-op."""

    collision: CollisionOptions = field(default_factory=CollisionOptions)
    density: float = 500.0  # kg/m^3, used where the source has no known mass
    max_resting_poses: int = 6
    recompute_collision: bool = False  # MSO: run CoACD instead of reusing model_collision_*.obj

    def digest(self) -> str:
        """A short stable hash of these options and the pipeline version."""
        text = json.dumps({"v": PIPELINE_VERSION, **asdict(self)}, sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:16]
