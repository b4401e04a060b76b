"""Yaw/pitch/roll (intrinsic z-y'-x'') conversions for the hand's cartesian pose.

Scalar `math` on purpose (the quaternion's compiled): these run every env step on 3x3
matrices, where numpy's per-call overhead would dominate.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numba import njit


def ypr_to_matrix(ypr: np.ndarray) -> np.ndarray:
    """Rotation matrix Rz(yaw) @ Ry(pitch) @ Rx(roll)."""
    yaw, pitch, roll = (float(v) for v in ypr)
    cy, cp, cr = math.cos(yaw), math.cos(pitch), math.cos(roll)
    sy, sp, sr = math.sin(yaw), math.sin(pitch), math.sin(roll)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


@njit(cache=True)
def _ypr_quat(ypr: np.ndarray, out: np.ndarray) -> None:
    """qz(yaw) qy(pitch) qx(roll) into `out` (compiled: it runs every env step)."""
    cy, sy = math.cos(0.5 * ypr[0]), math.sin(0.5 * ypr[0])
    cp, sp = math.cos(0.5 * ypr[1]), math.sin(0.5 * ypr[1])
    cr, sr = math.cos(0.5 * ypr[2]), math.sin(0.5 * ypr[2])
    out[0] = cy * cp * cr + sy * sp * sr
    out[1] = cy * cp * sr - sy * sp * cr
    out[2] = cy * sp * cr + sy * cp * sr
    out[3] = sy * cp * cr - cy * sp * sr


def ypr_to_quat(ypr: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of Rz(yaw) @ Ry(pitch) @ Rx(roll).

    `out` (float64, (4,)) receives it when given, saving an allocation every env step.
    """
    quat = np.empty(4) if out is None else out
    _ypr_quat(np.asarray(ypr, dtype=float), quat)
    return quat


def _ypr(rot: np.ndarray | Sequence[float]) -> tuple[float, float, float]:
    """Yaw, pitch, roll of a 3x3 or row-major (9,) rotation matrix (or a list of 9), as floats."""
    r = rot.reshape(9).tolist() if isinstance(rot, np.ndarray) else rot
    yaw = math.atan2(r[3], r[0])
    pitch = math.asin(min(1.0, max(-1.0, -r[6])))
    roll = math.atan2(r[7], r[8])
    return yaw, pitch, roll


def matrix_to_ypr(rot: np.ndarray) -> np.ndarray:
    """Yaw, pitch, roll of a rotation matrix, 3x3 or row-major (9,) (pitch in [-pi/2, pi/2])."""
    return np.array(_ypr(rot))


def cartesian_pose(pos: Sequence[float], rot: np.ndarray | Sequence[float]) -> np.ndarray:
    """A frame's position and yaw, pitch, roll (of its 3x3 or row-major 9 rotation) as one (6,)
    array; position and rotation as arrays or as lists (as the env has read them every step)."""
    return np.array([*pos, *_ypr(rot)])
