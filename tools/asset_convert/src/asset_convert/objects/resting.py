"""Stable resting poses: trimesh's quasi-static candidates, kept where MuJoCo settling agrees."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
import trimesh

from asset_convert.objects.settle import drop_spec, settle

MIN_PROBABILITY = 0.02  # drop candidate faces the object almost never lands on
MAX_TILT = np.deg2rad(10.0)  # settling may not rotate the object further than this
MAX_MOVED = 0.005  # m over the hold after settling (the check)
MAX_TURNED = np.deg2rad(3.0)  # rad over the hold after settling (the check)
SAME_UP = np.deg2rad(5.0)  # two poses whose up axes differ less are one pose (yaw is free)
_S = np.sqrt(0.5)
STANDING = {
    "z": ((1.0, 0.0, 0.0, 0.0),),
    "y": ((_S, _S, 0.0, 0.0), (_S, -_S, 0.0, 0.0)),
    "x": ((_S, 0.0, -_S, 0.0), (_S, 0.0, _S, 0.0)),
}
"""Orientations (wxyz) standing an object-frame axis vertical: z as modelled, x or y both ways."""


@dataclass(frozen=True)
class RestingPose:
    """A settled orientation (wxyz), its origin height above the table, its landing probability."""

    quat: tuple[float, float, float, float]
    height: float
    probability: float


def up_axis(quat: np.ndarray) -> np.ndarray:
    """World z seen in the body frame of orientation `quat` (what decides the resting face)."""
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, np.asarray(quat, dtype=float))
    return rot.reshape(3, 3)[2]


def candidates(
    parts: list[trimesh.Trimesh], limit: int, up: str = "z"
) -> list[tuple[np.ndarray, float]]:
    """The pose standing axis `up` vertical (`STANDING`: the likelier way up), then up to `limit`
    likeliest stable poses of the hull."""
    hull = trimesh.convex.convex_hull(np.vstack([p.vertices for p in parts]))
    transforms, probabilities = trimesh.poses.compute_stable_poses(hull, center_mass=np.zeros(3))
    found = []
    for transform, probability in zip(transforms, probabilities, strict=True):
        if probability < MIN_PROBABILITY or len(found) == limit:
            break
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, np.ascontiguousarray(transform[:3, :3]).ravel())
        found.append((quat, float(probability)))
    standing = [(quat, _likelihood(quat, found)) for quat in map(np.array, STANDING[up])]
    return [max(standing, key=lambda pose: pose[1]), *found]


def _likelihood(quat: np.ndarray, found: list[tuple[np.ndarray, float]]) -> float:
    """The landing probability of the found pose with the same up axis as `quat`; 0 if none."""
    axis = up_axis(quat)
    return next((p for q, p in found if up_axis(q) @ axis > np.cos(SAME_UP)), 0.0)


def resting_poses(
    object_xml: Path, parts: list[trimesh.Trimesh], limit: int, up: str = "z"
) -> list[RestingPose]:
    """The candidates that settle in MuJoCo without tipping and then stay put, in that order: the
    first is the graspable configuration (axis `up` vertical) where that is stable."""
    model = drop_spec(object_xml).compile()
    kept: list[RestingPose] = []
    ups: list[np.ndarray] = []
    for quat, probability in candidates(parts, limit, up):
        result = settle(model, quat)
        if result.tilt > MAX_TILT or result.moved > MAX_MOVED or result.turned > MAX_TURNED:
            continue
        up = up_axis(result.quat)
        if any(np.arccos(np.clip(up @ u, -1, 1)) < SAME_UP for u in ups):
            continue
        ups.append(up)
        kept.append(RestingPose(tuple(float(v) for v in result.quat), result.height, probability))
    return kept
