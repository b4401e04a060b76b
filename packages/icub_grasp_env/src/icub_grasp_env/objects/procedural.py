"""The seeded procedural pre-training set: generic graspable shapes `proc_000` .. `proc_127`."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import trimesh

from icub_grasp_env.objects import shapes

SEED = 20231  # fixed: the set is part of the project, the same everywhere
COUNT = 128
PREFIX = "proc_"
MASS_RANGE = (0.1, 1.0)  # kg
SIZE_RANGE = (0.04, 0.20)  # m, longest side


@dataclass(frozen=True)
class ProceduralShape:
    """One procedural object: its kind, full sizes (m), an extra shape parameter and mass (kg)."""

    name: str
    kind: str
    size: tuple[float, float, float]
    param: float
    mass: float


def _sizes(rng: np.random.Generator) -> tuple[float, float, float]:
    """Longest side in SIZE_RANGE, the other two at aspect ratios 0.3 .. 1 of it (>= 2.5 cm)."""
    longest = rng.uniform(*SIZE_RANGE)
    others = np.maximum(longest * rng.uniform(0.3, 1.0, size=2), 0.025)
    return float(longest), float(others[0]), float(others[1])


# kind -> its mesh from the sizes (a, b, c), a the longest, and the shape parameter p
KINDS: dict[str, Callable[[tuple[float, float, float], float], trimesh.Trimesh]] = {
    "box": lambda s, p: shapes.box(s[1], s[2], s[0]),
    "rounded_box": lambda s, p: shapes.rounded_box(s[1], s[2], s[0], 0.45 * p * min(s[1], s[2])),
    "cylinder": lambda s, p: shapes.cylinder(s[1], s[1], s[0]),
    "prism": lambda s, p: shapes.cylinder(s[1], s[1], s[0], sections=int(3 + p * 10)),
    "ellipsoid": lambda s, p: shapes.ellipsoid(s[0], s[1], s[2]),
    "capsule": lambda s, p: shapes.capsule(min(s[1], 0.8 * s[0]), s[0]),
    "frustum": lambda s, p: shapes.frustum(s[1], s[1], s[0], top=0.4 + p * 0.5),
    "bottle": lambda s, p: shapes.bottle(s[1], s[2], s[0], neck=0.25 + p * 0.4),
    "l_shape": lambda s, p: shapes.l_shape(s[0], s[1], s[2], arm=(0.3 + 0.3 * p) * s[1]),
    "t_shape": lambda s, p: shapes.t_shape(s[0], s[1], s[2], arm=(0.3 + 0.3 * p) * s[1]),
}
PARAM_RANGE = (0.1, 0.9)  # the shape parameter (0 .. 1, its meaning set per kind)


def procedural_names() -> list[str]:
    """All procedural object names."""
    return [f"{PREFIX}{i:03d}" for i in range(COUNT)]


def procedural_shape(name: str) -> ProceduralShape:
    """The parameters of procedural object `name`, drawn from its own seeded generator."""
    index = int(name.removeprefix(PREFIX))
    rng = np.random.default_rng([SEED, index])
    kind = list(KINDS)[index % len(KINDS)]
    return ProceduralShape(
        name=name,
        kind=kind,
        size=_sizes(rng),
        param=float(rng.uniform(*PARAM_RANGE)),
        mass=float(rng.uniform(*MASS_RANGE)),
    )


def procedural_mesh(shape: ProceduralShape) -> trimesh.Trimesh:
    """The mesh of a procedural shape."""
    return KINDS[shape.kind](shape.size, shape.param)


def is_procedural(name: str) -> bool:
    """True for `proc_000` .. `proc_127`."""
    suffix = name.removeprefix(PREFIX)
    return name.startswith(PREFIX) and suffix.isdigit() and len(suffix) == 3 and int(suffix) < COUNT
