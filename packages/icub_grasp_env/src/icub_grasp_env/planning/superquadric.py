"""The superquadric shape model of the grasp planner (docs/task.md section 3)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from icub_grasp_env.planning.rotations import matrix_to_zyz, zyz_to_matrix

_TINY = 1e-12  # floor of |coordinate| / size, so that log() stays finite on the axes


class InsideOutsideTerms(NamedTuple):
    """The pieces of log F at local points, shared by F, the surface normal and the fit Jacobian.

    With a = (2/e2) ln|x/l1|, b = (2/e2) ln|y/l2|, S = logaddexp(a, b), A = (e2/e1) S,
    B = (2/e1) ln|z/l3|: log F = logaddexp(A, B); alpha = softmax weight of a in S
    (beta = 1 - alpha), gamma = softmax weight of A in log F (delta = 1 - gamma).
    """

    log_f: np.ndarray
    a: np.ndarray
    b: np.ndarray
    s: np.ndarray
    big_a: np.ndarray
    big_b: np.ndarray
    alpha: np.ndarray
    gamma: np.ndarray


def inside_outside_terms(
    local: np.ndarray, sizes: np.ndarray, e1: float, e2: float
) -> InsideOutsideTerms:
    """log F and its softmax weights at points in the superquadric frame, overflow-free."""
    log_ratio = np.log(np.maximum(np.abs(local) / sizes, _TINY))
    a = (2.0 / e2) * log_ratio[:, 0]
    b = (2.0 / e2) * log_ratio[:, 1]
    s = np.logaddexp(a, b)
    big_a = (e2 / e1) * s
    big_b = (2.0 / e1) * log_ratio[:, 2]
    log_f = np.logaddexp(big_a, big_b)
    alpha = np.exp(a - s)
    gamma = np.exp(big_a - log_f)
    return InsideOutsideTerms(log_f, a, b, s, big_a, big_b, alpha, gamma)


def safe_coordinates(local: np.ndarray) -> np.ndarray:
    """Local coordinates with |value| floored at 1e-12 (sign kept), for terms divided by them."""
    return np.where(local >= 0.0, 1.0, -1.0) * np.maximum(np.abs(local), _TINY)


@dataclass(frozen=True)
class Superquadric:
    """A superquadric: half sizes l1, l2, l3 (m), exponents e1 (z) and e2 (xy), pose in the world.

    Its inside-outside function in its own frame is
    F = (|x/l1|^(2/e2) + |y/l2|^(2/e2))^(e2/e1) + |z/l3|^(2/e1): F < 1 inside, F = 1 on the surface.
    `rotation` holds the superquadric's axes as columns (world from local).
    """

    sizes: np.ndarray
    e1: float
    e2: float
    center: np.ndarray
    rotation: np.ndarray

    def __post_init__(self) -> None:
        """Store float arrays of the right shapes; reject non-positive sizes or exponents."""
        sizes = np.asarray(self.sizes, dtype=float).reshape(3)
        center = np.asarray(self.center, dtype=float).reshape(3)
        rotation = np.asarray(self.rotation, dtype=float).reshape(3, 3)
        if np.any(sizes <= 0.0) or self.e1 <= 0.0 or self.e2 <= 0.0:
            raise ValueError(
                f"superquadric sizes {sizes.tolist()} and exponents ({self.e1}, {self.e2}) must "
                "be positive"
            )
        if not np.allclose(rotation.T @ rotation, np.eye(3), atol=1e-6):
            raise ValueError("superquadric rotation must be an orthonormal 3x3 matrix")
        object.__setattr__(self, "sizes", sizes)
        object.__setattr__(self, "center", center)
        object.__setattr__(self, "rotation", rotation)
        object.__setattr__(self, "e1", float(self.e1))
        object.__setattr__(self, "e2", float(self.e2))

    @classmethod
    def from_euler_zyz(
        cls, sizes: np.ndarray, e1: float, e2: float, center: np.ndarray, angles: np.ndarray
    ) -> Superquadric:
        """Build from intrinsic ZYZ Euler angles (radians), the parameters of the fit."""
        return cls(sizes, e1, e2, center, zyz_to_matrix(np.asarray(angles, dtype=float)))

    @property
    def euler_zyz(self) -> np.ndarray:
        """The orientation as intrinsic ZYZ Euler angles (radians)."""
        return matrix_to_zyz(self.rotation)

    @property
    def params(self) -> np.ndarray:
        """The fit's parameter vector [l1, l2, l3, e1, e2, centre (3), ZYZ angles (3)]."""
        return np.concatenate([self.sizes, [self.e1, self.e2], self.center, self.euler_zyz])

    def to_local(self, points: np.ndarray) -> np.ndarray:
        """World points (N, 3) in the superquadric frame."""
        return (np.asarray(points, dtype=float) - self.center) @ self.rotation

    def to_world(self, local: np.ndarray) -> np.ndarray:
        """Superquadric-frame points (N, 3) in the world frame."""
        return np.asarray(local, dtype=float) @ self.rotation.T + self.center

    def inside_outside(self, points: np.ndarray) -> np.ndarray:
        """F at world points (N, 3): < 1 inside, 1 on the surface, > 1 outside."""
        local = self.to_local(np.atleast_2d(points))
        with np.errstate(over="ignore"):
            return np.exp(inside_outside_terms(local, self.sizes, self.e1, self.e2).log_f)

    def radial_distance(self, directions: np.ndarray) -> np.ndarray:
        """Distance from the centre to the surface along world unit directions (N, 3)."""
        local = np.atleast_2d(directions) @ self.rotation
        log_f = inside_outside_terms(local, self.sizes, self.e1, self.e2).log_f
        return np.exp(-0.5 * self.e1 * log_f)  # F is homogeneous of degree 2/e1

    def normals(self, points: np.ndarray) -> np.ndarray:
        """Outward unit world normals (N, 3) of the level sets of F through world points."""
        local = self.to_local(np.atleast_2d(points))
        t = inside_outside_terms(local, self.sizes, self.e1, self.e2)
        q = safe_coordinates(local)
        grad = np.stack(
            [
                t.gamma * t.alpha / q[:, 0],
                t.gamma * (1 - t.alpha) / q[:, 1],
                (1 - t.gamma) / q[:, 2],
            ],
            axis=1,
        )
        grad /= np.linalg.norm(grad, axis=1, keepdims=True)
        return grad @ self.rotation.T

    def sample_surface(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """n world points on the surface, close to uniform per area (for tests and plots).

        Radial projection of uniform directions, resampled by the area each direction covers
        (r^2 / |n . u|), so that flat faces and sharp edges are neither empty nor crowded.
        """
        u = rng.normal(size=(20 * n, 3))
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        world_u = u @ self.rotation.T
        r = self.radial_distance(world_u)
        points = self.center + r[:, None] * world_u
        cos = np.abs(np.sum(self.normals(points) * world_u, axis=1))
        weights = r**2 / np.maximum(cos, 1e-3)
        chosen = rng.choice(len(points), size=n, replace=False, p=weights / weights.sum())
        return points[chosen]
