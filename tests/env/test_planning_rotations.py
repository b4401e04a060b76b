"""Rotation helpers: exponential map, its left Jacobian, ZYZ angles."""

from __future__ import annotations

import numpy as np
from icub_grasp_env.planning.rotations import (
    exp_so3,
    left_jacobian_so3,
    matrix_to_zyz,
    skew,
    zyz_to_matrix,
)
from scipy.spatial.transform import Rotation


def test_exp_matches_scipy_including_tiny_angles() -> None:
    for w in ([0.3, -1.2, 2.0], [1e-10, 0.0, -2e-10], [0.0, 0.0, np.pi]):
        np.testing.assert_allclose(
            exp_so3(np.array(w)), Rotation.from_rotvec(w).as_matrix(), atol=1e-12
        )


def test_left_jacobian_matches_finite_differences() -> None:
    w = np.array([0.4, -0.7, 1.1])
    dw = 1e-7
    jac = left_jacobian_so3(w)
    for k in range(3):
        step = np.zeros(3)
        step[k] = dw
        # d exp(w) exp(w)^T = [J_l dw]x
        numeric = (exp_so3(w + step) - exp_so3(w - step)) / (2 * dw) @ exp_so3(w).T
        np.testing.assert_allclose(numeric, skew(jac[:, k]), atol=1e-6)


def test_zyz_round_trip_and_convention() -> None:
    angles = np.array([0.5, 1.0, -0.3])
    rz = lambda a: Rotation.from_euler("z", a).as_matrix()  # noqa: E731
    ry = Rotation.from_euler("y", angles[1]).as_matrix()
    np.testing.assert_allclose(
        zyz_to_matrix(angles), rz(angles[0]) @ ry @ rz(angles[2]), atol=1e-12
    )
    np.testing.assert_allclose(matrix_to_zyz(zyz_to_matrix(angles)), angles, atol=1e-12)
