"""The superquadric model: inside-outside function, frames, normals and surface sampling."""

from __future__ import annotations

import numpy as np
import pytest
from icub_grasp_env.planning import Superquadric
from scipy.spatial.transform import Rotation

SHAPES = {"box": (0.1, 0.1), "cylinder": (0.1, 1.0), "ellipsoid": (1.0, 1.0)}


def _random_superquadric(rng: np.random.Generator, e1: float, e2: float) -> Superquadric:
    """A superquadric of random sizes and pose."""
    return Superquadric(
        rng.uniform(0.02, 0.1, 3),
        e1,
        e2,
        rng.uniform(-0.5, 0.5, 3),
        Rotation.random(random_state=7).as_matrix(),
    )


@pytest.mark.parametrize("shape", SHAPES)
def test_surface_samples_have_f_equal_one(shape: str) -> None:
    rng = np.random.default_rng(0)
    sq = _random_superquadric(rng, *SHAPES[shape])
    points = sq.sample_surface(300, rng)
    assert points.shape == (300, 3)
    np.testing.assert_allclose(sq.inside_outside(points), 1.0, rtol=1e-9)


def test_inside_outside_at_known_points() -> None:
    sq = Superquadric([0.1, 0.2, 0.3], 0.5, 1.0, [1.0, 2.0, 3.0], np.eye(3))
    f = sq.inside_outside(np.array([[1.1, 2.0, 3.0], [1.0, 2.2, 3.0], [1.0, 2.0, 3.3]]))
    np.testing.assert_allclose(f, 1.0, rtol=1e-12)
    assert sq.inside_outside(np.array([1.0, 2.0, 3.0]))[0] < 1e-6
    # F is homogeneous of degree 2/e1: twice as far out on the x axis gives 2^(2/e1)
    np.testing.assert_allclose(sq.inside_outside(np.array([1.2, 2.0, 3.0])), 2.0**4, rtol=1e-12)


def test_frames_and_euler_angles_round_trip() -> None:
    rng = np.random.default_rng(1)
    angles = np.array([0.3, 1.1, -2.0])
    sq = Superquadric.from_euler_zyz([0.05, 0.04, 0.03], 1.0, 1.0, [0.1, 0.2, 0.3], angles)
    np.testing.assert_allclose(sq.euler_zyz, angles, atol=1e-12)
    np.testing.assert_allclose(sq.params[8:], angles, atol=1e-12)
    np.testing.assert_allclose(sq.params[:5], [0.05, 0.04, 0.03, 1.0, 1.0])
    points = rng.normal(size=(10, 3))
    np.testing.assert_allclose(sq.to_world(sq.to_local(points)), points, atol=1e-12)
    # local x axis of the superquadric is the first column of its rotation
    np.testing.assert_allclose(
        sq.to_local(sq.center + sq.rotation[:, 0]), [1.0, 0.0, 0.0], atol=1e-12
    )


def test_radial_distance_reaches_the_surface() -> None:
    rng = np.random.default_rng(2)
    sq = _random_superquadric(rng, 0.3, 0.7)
    u = rng.normal(size=(50, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    surface = sq.center + sq.radial_distance(u)[:, None] * u
    np.testing.assert_allclose(sq.inside_outside(surface), 1.0, rtol=1e-9)


def test_normals_follow_the_gradient_of_f() -> None:
    rng = np.random.default_rng(3)
    sq = _random_superquadric(rng, 0.6, 0.8)
    points = sq.sample_surface(20, rng)
    h = 1e-7
    grad = np.stack(
        [
            (sq.inside_outside(points + h * e) - sq.inside_outside(points - h * e)) / (2 * h)
            for e in np.eye(3)
        ],
        axis=1,
    )
    grad /= np.linalg.norm(grad, axis=1, keepdims=True)
    np.testing.assert_allclose(sq.normals(points), grad, atol=1e-5)
    # outward: a small step along the normal leaves the superquadric
    assert np.all(sq.inside_outside(points + 1e-3 * sq.normals(points)) > 1.0)


@pytest.mark.parametrize(
    ("sizes", "e1", "rotation", "message"),
    [
        ([0.1, -0.1, 0.1], 1.0, np.eye(3), "must be positive"),
        ([0.1, 0.1, 0.1], 0.0, np.eye(3), "must be positive"),
        ([0.1, 0.1, 0.1], 1.0, 2 * np.eye(3), "orthonormal"),
    ],
)
def test_invalid_superquadric_is_rejected(sizes, e1, rotation, message) -> None:
    with pytest.raises(ValueError, match=message):
        Superquadric(sizes, e1, 1.0, np.zeros(3), rotation)
