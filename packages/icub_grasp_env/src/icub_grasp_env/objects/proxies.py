"""Shape proxies of the seven paper objects with the paper's dimensions and masses
(docs/task.md section 2)."""

from __future__ import annotations

from collections.abc import Callable

import trimesh

from icub_grasp_env.converter import BY_SHORT_NAME, YcbObject
from icub_grasp_env.objects import shapes

# short name -> mesh of the paper's dimensions (x footprint, y depth, z height)
BUILDERS: dict[str, Callable[[float, float, float], trimesh.Trimesh]] = {
    "sugar_box": lambda x, y, z: shapes.rounded_box(x, y, z, radius=0.003),
    "tomato_soup_can": lambda x, y, z: shapes.cylinder(x, y, z),
    "mustard_bottle": lambda x, y, z: shapes.bottle(x, y, z, neck=0.3),
    "pudding_box": shapes.box,
    "potted_meat_can": lambda x, y, z: shapes.rounded_box(x, y, z, radius=0.012),
    "bleach_cleanser": lambda x, y, z: shapes.bottle(x, y, z, neck=0.4),
    "power_drill": shapes.drill,
}

PROXY_NAMES: tuple[str, ...] = tuple(BUILDERS)


def proxy_row(name: str) -> YcbObject:
    """The YCB table row behind proxy `name` (a short name)."""
    return BY_SHORT_NAME[name]


def proxy_mesh(name: str) -> trimesh.Trimesh:
    """The proxy mesh of paper object `name` at its table dimensions."""
    return BUILDERS[name](*proxy_row(name).dimensions)
