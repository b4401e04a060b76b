"""Dict (or Box) observations to flat float vectors, keys in a fixed sorted order."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

from resprect_agent.errors import EnvSetupError


class ObsFlattener:
    """Concatenates the entries of a Dict observation in sorted key order (a Box passes through)."""

    def __init__(self, space: spaces.Space) -> None:
        if isinstance(space, spaces.Dict):
            items = sorted(space.spaces.items())
        elif isinstance(space, spaces.Box):
            items = [("", space)]
        else:
            raise EnvSetupError(f"observation space {space} is neither Dict nor Box")
        for key, sub in items:
            if not isinstance(sub, spaces.Box):
                raise EnvSetupError(f"observation entry {key!r} is {sub}, expected a Box")
        self.shapes: dict[str, tuple[int, ...]] = {k: tuple(s.shape) for k, s in items}
        self.slices: dict[str, slice] = {}
        start = 0
        for key, shape in self.shapes.items():
            size = int(np.prod(shape))
            self.slices[key] = slice(start, start + size)
            start += size
        self.dim = start

    def __call__(self, obs: Any) -> np.ndarray:
        """One observation as a float32 vector of length ``dim``."""
        if "" in self.shapes:
            return np.asarray(obs, dtype=np.float32).reshape(-1)
        return np.concatenate(
            [np.asarray(obs[k], dtype=np.float32).reshape(-1) for k in self.shapes]
        )

    def indices_without(self, key: str) -> np.ndarray:
        """Positions in the flat vector of every entry except ``key``."""
        drop = self.slices[key]
        return np.array([i for i in range(self.dim) if not drop.start <= i < drop.stop])

    def describe(self) -> dict[str, list[int]]:
        """Key -> shape, the layout a checkpoint records to check it against an env."""
        return {k: list(s) for k, s in self.shapes.items()}
