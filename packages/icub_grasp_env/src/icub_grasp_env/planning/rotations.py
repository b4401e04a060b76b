"""Rotation helpers of the planner: exp map and its left Jacobian, ZYZ angles, rotation errors."""

from __future__ import annotations

import warnings

import numpy as np
from scipy.spatial.transform import Rotation


def skew(v: np.ndarray) -> np.ndarray:
    """The cross-product matrix [v]x, so that skew(v) @ u == cross(v, u)."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def exp_so3(w: np.ndarray) -> np.ndarray:
    """Rotation matrix of the rotation vector w (Rodrigues' formula)."""
    theta = float(np.linalg.norm(w))
    k = skew(w)
    if theta < 1e-8:
        return np.eye(3) + k + 0.5 * k @ k
    return np.eye(3) + (np.sin(theta) / theta) * k + ((1.0 - np.cos(theta)) / theta**2) * (k @ k)


def left_jacobian_so3(w: np.ndarray) -> np.ndarray:
    """Left Jacobian J_l(w) of SO(3): d exp(w) = [J_l(w) dw]x exp(w)."""
    theta = float(np.linalg.norm(w))
    k = skew(w)
    if theta < 1e-6:
        return np.eye(3) + 0.5 * k + (k @ k) / 6.0
    return (
        np.eye(3)
        + ((1.0 - np.cos(theta)) / theta**2) * k
        + ((theta - np.sin(theta)) / theta**3) * (k @ k)
    )


def zyz_to_matrix(angles: np.ndarray) -> np.ndarray:
    """Rotation matrix Rz(a) Ry(b) Rz(c) of intrinsic ZYZ Euler angles (a, b, c) in radians."""
    return Rotation.from_euler("ZYZ", angles).as_matrix()


def matrix_to_zyz(r: np.ndarray) -> np.ndarray:
    """Intrinsic ZYZ Euler angles (radians) of a rotation matrix."""
    with warnings.catch_warnings():  # gimbal lock at b = 0 is expected for upright objects
        warnings.simplefilter("ignore", UserWarning)
        return Rotation.from_matrix(r).as_euler("ZYZ")


def rotation_error(target: np.ndarray, current: np.ndarray) -> np.ndarray:
    """World-frame rotation vector taking `current` to `target` (both 3x3)."""
    err = target @ current.T
    axis = np.array([err[2, 1] - err[1, 2], err[0, 2] - err[2, 0], err[1, 0] - err[0, 1]])
    sin, cos = 0.5 * float(np.linalg.norm(axis)), 0.5 * (float(np.trace(err)) - 1.0)
    angle = np.arctan2(sin, cos)
    if sin > 1e-6:
        return axis * (0.5 * angle / sin)
    if cos > 0.0:  # small angle: the skew part is the rotation vector
        return 0.5 * axis
    # near pi: the axis is the dominant column of (err + I) / 2
    sym = 0.5 * (err + np.eye(3))
    k = int(np.argmax(np.diag(sym)))
    axis = sym[:, k] / np.sqrt(max(sym[k, k], 1e-12))
    return angle * axis / np.linalg.norm(axis)
