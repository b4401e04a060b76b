"""Validation of the env's keyword arguments: a bad value fails at construction, clearly."""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from icub_grasp_env.envs.grasp_planners import PLANNERS, GraspPlanner, ViewGraspPlanner
from icub_grasp_env.errors import InvalidArgumentError
from icub_grasp_env.objects import object_sets

RENDER_MODES = ("rgb_array", "human")
MAX_IMAGE_SIDE = 1024


def render_mode(mode: str | None) -> str | None:
    """None, "rgb_array", or "human" (which needs a display for its window)."""
    choice("render_mode", mode, (None, *RENDER_MODES))
    if mode == "human" and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise InvalidArgumentError(
            "render_mode='human' needs a display (DISPLAY is not set); use render_mode='rgb_array'"
        )
    return mode


def is_object_set(obj) -> bool:
    """True when `obj` names one of the library's object sets."""
    return isinstance(obj, str) and obj in object_sets()


def object_choices(obj: str | Path | Sequence[str | Path]) -> list[str]:
    """The objects an episode draws from: a named set, one name or path, or a list of them."""
    sets = object_sets()
    if isinstance(obj, (str, Path)):
        return list(sets[obj]) if isinstance(obj, str) and obj in sets else [str(obj)]
    if isinstance(obj, Sequence) and obj and all(isinstance(o, (str, Path)) for o in obj):
        return [str(o) for o in obj]
    raise InvalidArgumentError(
        f"obj={obj!r} is not an object: give a name or an MJCF path, a non-empty list of them, "
        f"or one of the sets {sorted(sets)}"
    )


def grasp_planner(
    planner: str | GraspPlanner | ViewGraspPlanner, vgn_weights: str | Path | None = None
) -> GraspPlanner | ViewGraspPlanner:
    """A planner instance from its name (or the planner object itself).

    "vgn" loads VGN's weights from `vgn_weights`, else $ICUB_GRASP_VGN_WEIGHTS (a one-line
    `WeightsFileError` when missing or wrong); `vgn_weights` with another planner is an error.
    """
    if vgn_weights is not None and planner != "vgn":
        raise InvalidArgumentError(
            f"vgn_weights={str(vgn_weights)!r} is only read with grasp_planner='vgn', got "
            f"grasp_planner={planner!r}"
        )
    if planner == "vgn":
        from icub_grasp_env.envs.vgn_planner import VGNPlanner  # torch loads only for VGN

        return VGNPlanner(vgn_weights)
    if isinstance(planner, str) and planner in PLANNERS:
        return PLANNERS[planner]()
    if not isinstance(planner, str) and isinstance(planner, (GraspPlanner, ViewGraspPlanner)):
        return planner
    raise InvalidArgumentError(
        f"grasp_planner={planner!r} is unknown: use one of {sorted([*PLANNERS, 'vgn'])} or an "
        "object with plan(points, table_height, rng)"
    )


def choice(name: str, value, allowed: Sequence) -> None:
    """Reject a value that is not one of `allowed`."""
    if value not in allowed:
        raise InvalidArgumentError(f"{name}={value!r} is not allowed: use one of {list(allowed)}")


def flag(name: str, value) -> bool:
    """A boolean argument."""
    if not isinstance(value, (bool, np.bool_)):
        raise InvalidArgumentError(f"{name}={value!r} must be True or False")
    return bool(value)


def positive_int(name: str, value) -> int:
    """A strictly positive integer argument."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value <= 0:
        raise InvalidArgumentError(f"{name}={value!r} must be a positive integer")
    return int(value)


def image_size(value) -> tuple[int, int]:
    """(height, width) of the pixel observations, each in 1..MAX_IMAGE_SIDE."""
    if (
        isinstance(value, Sequence)
        and len(value) == 2
        and all(isinstance(v, (int, np.integer)) and 0 < v <= MAX_IMAGE_SIDE for v in value)
    ):
        return int(value[0]), int(value[1])
    raise InvalidArgumentError(
        f"image_size={value!r} must be (height, width) with integers in 1..{MAX_IMAGE_SIDE}"
    )


def band(name: str, value, within: tuple[float, float]) -> tuple[float, float]:
    """A placement range (low, high) with low <= high, inside `within`."""
    if (
        isinstance(value, Sequence)
        and len(value) == 2
        and all(isinstance(v, (int, float, np.floating, np.integer)) for v in value)
        and within[0] <= value[0] <= value[1] <= within[1]
    ):
        return float(value[0]), float(value[1])
    raise InvalidArgumentError(
        f"{name}={value!r} must be (low, high) with {within[0]:g} <= low <= high <= {within[1]:g} "
        "(world metres on the table)"
    )
