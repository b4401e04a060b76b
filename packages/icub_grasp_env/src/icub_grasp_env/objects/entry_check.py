"""Checks of one entry of the user's library manifest before the env uses it.

The manifest is a file a user can edit, copy from another machine or half-write, so each entry
is checked field by field (types, ranges, the model path inside the library): a bad one is one
line naming the entry and the field, and the other entries stay usable.
"""

from __future__ import annotations

import math
import reprlib
from collections.abc import Callable
from pathlib import Path

from icub_grasp_env.converter import model_path

SOURCES = ("scan", "mso", "mesh", "proxy", "procedural")  # what asset-convert writes
QUAT_NORM_TOLERANCE = 1e-3


def _finite(value: object) -> bool:
    """A JSON number (not a boolean) that is finite."""
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def _positive(value: object) -> bool:
    return _finite(value) and value > 0


def _text(value: object) -> bool:
    return isinstance(value, str) and bool(value)


def _positive_triple(value: object) -> bool:
    return isinstance(value, list) and len(value) == 3 and all(_positive(v) for v in value)


def _unit_quaternion(value: object) -> bool:
    return (
        isinstance(value, list)
        and len(value) == 4
        and all(_finite(v) for v in value)
        and abs(math.hypot(*value) - 1.0) < QUAT_NORM_TOLERANCE
    )


def _field(
    fields: dict, name: str, ok: Callable[[object], bool], expected: str, where: str = ""
) -> str | None:
    """Why `fields[name]` is missing or not `expected`; None when `ok` accepts it."""
    label = f"{where}.{name}" if where else name
    if name not in fields:
        return f"field {label!r} is missing"
    if not ok(fields[name]):
        return f"field {label!r}: {reprlib.repr(fields[name])} is not {expected}"
    return None


def _poses_problem(entry: dict) -> str | None:
    """Why the entry's `resting_poses` is not a non-empty list of {quat, height}; None if it is."""
    expected = "a non-empty list of {quat, height}"
    problem = _field(entry, "resting_poses", lambda v: isinstance(v, list) and bool(v), expected)
    if problem:
        return problem
    for k, pose in enumerate(entry["resting_poses"]):
        where = f"resting_poses[{k}]"
        if not isinstance(pose, dict):
            return f"field {where!r}: {reprlib.repr(pose)} is not a {{quat, height}} object"
        problem = _field(
            pose, "quat", _unit_quaternion, "4 finite numbers of norm 1 (w, x, y, z)", where
        ) or _field(pose, "height", _positive, "a positive finite number (m)", where)
        if problem:
            return problem
    return None


def _mjcf_problem(library: Path, mjcf: str) -> str | None:
    """Why `mjcf` names no object MJCF inside `library`; None when it does."""
    path = model_path(library, mjcf)
    if path is None:
        return f"field 'mjcf': {mjcf!r} leads outside the library folder {library}"
    if path.suffix != ".xml":
        return f"field 'mjcf': {mjcf!r} is not an .xml file"
    if not path.is_file():
        return f"field 'mjcf': {mjcf!r} is no file in {library}"
    return None


def entry_problem(library: Path, key: str, entry: object) -> str | None:
    """What is wrong with entry `key` of `library`'s manifest (the first bad field and why), or
    None when the env can use it."""
    if not isinstance(entry, dict):
        return f"is {reprlib.repr(entry)}, not an object of fields"
    return (
        _field(entry, "name", lambda v: v == key, f"the entry's own key {key!r}")
        or _field(entry, "id", _text, "a non-empty string")
        or _field(entry, "source", lambda v: v in SOURCES, f"one of {', '.join(SOURCES)}")
        or _field(entry, "mass", _positive, "a positive finite number (kg)")
        or _field(entry, "dimensions", _positive_triple, "3 positive finite numbers (m)")
        or _poses_problem(entry)
        or _field(entry, "mjcf", _text, "a path inside the library (a string)")
        or _mjcf_problem(library, entry["mjcf"])
    )
