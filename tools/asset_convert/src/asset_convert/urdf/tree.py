"""The URDF kinematic tree regrouped into MuJoCo bodies: welds, drops and fixed-joint merging."""

from __future__ import annotations

import difflib
from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np
import yourdfpy

from asset_convert.errors import AssetConvertError

MOVABLE_TYPES = ("revolute", "continuous", "prismatic")


@dataclass
class LinkPlacement:
    """A URDF link inside a body: `pose` (4x4) places the link frame in the body frame."""

    link: yourdfpy.Link
    pose: np.ndarray
    merged: bool  # reached by a fixed or welded joint (False for the body's own link)


@dataclass
class BodyPlan:
    """One MuJoCo body: its own link, the links merged into it and the joint that moves it."""

    name: str
    parent: str | None
    pose: np.ndarray  # 4x4, body frame in the parent body's frame (identity for the root)
    joint: yourdfpy.Joint | None
    links: list[LinkPlacement] = field(default_factory=list)


@dataclass
class TreePlan:
    """The bodies in parent-before-child order and what was welded or dropped."""

    bodies: list[BodyPlan]
    welded: list[str]
    dropped: list[str]
    dropped_links: list[str]


def check_joint_names(names: Iterable[str], known: list[str], option: str) -> list[str]:
    """`names` as a list; raises naming the first unknown joint and its close matches."""
    names = list(names)
    for name in names:
        if name not in known:
            close = difflib.get_close_matches(name, known, n=3, cutoff=0.5)
            hint = f"did you mean {', '.join(close)}?" if close else "no similar joint name"
            raise AssetConvertError(f"unknown joint {name!r} to {option}: {hint}")
    return names


def _root_link(robot: yourdfpy.Robot) -> str:
    """The one link that is no joint's child; raises on dangling joints or several roots."""
    links = {link.name for link in robot.links}
    children: set[str] = set()
    for joint in robot.joints:
        for end in (joint.parent, joint.child):
            if end not in links:
                raise AssetConvertError(
                    f"joint {joint.name!r} names link {end!r} that the URDF does not define"
                )
        if joint.child in children:
            raise AssetConvertError(f"link {joint.child!r} is the child of two joints")
        children.add(joint.child)
    roots = sorted(links - children)
    if len(roots) != 1:
        raise AssetConvertError(f"the URDF must have one root link, found {roots or 'none'}")
    return roots[0]


def _origin(joint: yourdfpy.Joint) -> np.ndarray:
    """The joint's origin transform (identity when the URDF omits it)."""
    return np.eye(4) if joint.origin is None else np.asarray(joint.origin, dtype=float)


def plan_bodies(robot: yourdfpy.Robot, weld: Iterable[str], drop: Iterable[str]) -> TreePlan:
    """Group links into bodies: fixed or welded joints merge, dropped joints cut their subtree."""
    known = [joint.name for joint in robot.joints]
    weld = check_joint_names(weld, known, "weld")
    drop = check_joint_names(drop, known, "drop")
    both = sorted(set(weld) & set(drop))
    if both:
        raise AssetConvertError(f"joint {both[0]!r} is both welded and dropped; pick one")
    root = _root_link(robot)
    links = {link.name: link for link in robot.links}
    child_joints: dict[str, list[yourdfpy.Joint]] = {}
    for joint in robot.joints:
        child_joints.setdefault(joint.parent, []).append(joint)

    root_body = BodyPlan(root, None, np.eye(4), None)
    bodies, dropped_links, stack = [root_body], [], [(root, root_body, np.eye(4), False)]
    while stack:
        name, body, pose, merged = stack.pop()
        body.links.append(LinkPlacement(links[name], pose, merged))
        visits = []  # children in URDF order, so that bodies keep the URDF's order
        for joint in child_joints.get(name, []):
            if joint.name in drop:
                dropped_links.extend(_subtree(joint.child, child_joints))
                continue
            child_pose = pose @ _origin(joint)
            if joint.type == "fixed" or joint.name in weld:
                visits.append((joint.child, body, child_pose, True))
            elif joint.type in MOVABLE_TYPES:
                child = BodyPlan(joint.child, body.name, child_pose, joint)
                bodies.append(child)
                visits.append((joint.child, child, np.eye(4), False))
            else:
                raise AssetConvertError(
                    f"joint {joint.name!r} has type {joint.type!r}, which is not supported; "
                    f"weld or drop it (--weld {joint.name})"
                )
        stack.extend(reversed(visits))
    return TreePlan(bodies, weld, drop, dropped_links)


def _subtree(link: str, child_joints: dict[str, list[yourdfpy.Joint]]) -> list[str]:
    """The names of `link` and every link below it."""
    names, stack = [], [link]
    while stack:
        name = stack.pop()
        names.append(name)
        stack.extend(joint.child for joint in child_joints.get(name, []))
    return names
