"""The superquadric fit recovers known superquadrics from noisy full and partial surface samples."""

from __future__ import annotations

import numpy as np
import pytest
from icub_grasp_env.planning import Superquadric, fit_superquadric
from icub_grasp_env.planning.superquadric_fit import SuperquadricResiduals, _start_frames
from scipy.spatial.transform import Rotation

SHAPES = {"box": (0.1, 0.1), "cylinder": (0.1, 1.0), "ellipsoid": (1.0, 1.0)}
NOISE = 0.001  # m, standard deviation of the sensor noise added to surface samples


def _known(shape: str, rng: np.random.Generator) -> Superquadric:
    """A superquadric of the given shape with distinct half sizes (3 to 8 cm) and a random pose."""
    sizes = rng.permutation([0.03, 0.05, 0.08]) * rng.uniform(0.9, 1.1, 3)
    if shape == "cylinder":
        sizes[1] = sizes[0]  # circular cross-section around the local z axis
    rotation = Rotation.random(random_state=int(rng.integers(2**31))).as_matrix()
    return Superquadric(sizes, *SHAPES[shape], rng.uniform(-0.5, 0.5, 3), rotation)


def _matched_sizes(fit: Superquadric, truth: Superquadric) -> np.ndarray:
    """The fitted half sizes reordered to the true axes they lie along."""
    alignment = np.abs(fit.rotation.T @ truth.rotation)  # [fitted axis, true axis]
    return fit.sizes[np.argmax(alignment, axis=0)]


def _noisy_samples(sq: Superquadric, n: int, rng: np.random.Generator) -> np.ndarray:
    """n surface points with isotropic Gaussian noise."""
    return sq.sample_surface(n, rng) + rng.normal(scale=NOISE, size=(n, 3))


def test_jacobian_matches_finite_differences() -> None:
    rng = np.random.default_rng(0)
    problem = SuperquadricResiduals(
        rng.normal(scale=0.05, size=(40, 3)), Rotation.random(random_state=3).as_matrix()
    )
    x = np.array([0.04, 0.03, 0.06, 0.4, 0.7, 0.01, -0.01, 0.02, 0.3, -0.2, 0.5])
    numeric = np.empty((40, 11))
    for k in range(11):
        step = np.zeros(11)
        step[k] = 1e-7
        numeric[:, k] = (problem.residuals(x + step) - problem.residuals(x - step)) / 2e-7
    analytic = problem.jacobian(x)
    np.testing.assert_allclose(analytic, numeric, atol=1e-6 * np.abs(numeric).max())


def test_residuals_are_the_spec_cost_terms() -> None:
    sq = Superquadric.from_euler_zyz([0.03, 0.04, 0.05], 0.5, 0.8, [0.1, 0.0, 0.9], [0.2, 0.3, 0.4])
    points = np.random.default_rng(1).normal(scale=0.05, size=(30, 3)) + sq.center
    x = np.concatenate([sq.sizes, [sq.e1, sq.e2], sq.center, np.zeros(3)])
    res = SuperquadricResiduals(points, sq.rotation).residuals(x)
    expected = np.prod(sq.sizes) * np.mean((sq.inside_outside(points) ** sq.e1 - 1.0) ** 2)
    assert np.mean(res**2) == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize("shape", SHAPES)
def test_fit_recovers_sizes_and_centre_from_full_surface(shape: str) -> None:
    rng = np.random.default_rng(10)
    for _ in range(8):
        truth = _known(shape, rng)
        fit = fit_superquadric(_noisy_samples(truth, 1000, rng), rng=rng)
        np.testing.assert_allclose(_matched_sizes(fit, truth), truth.sizes, rtol=0.05)
        assert np.linalg.norm(fit.center - truth.center) < 0.002
        e1, e2 = SHAPES[shape]
        assert abs(fit.e1 - e1) < 0.25 and abs(fit.e2 - e2) < 0.25, (fit.e1, fit.e2)


def _standing(shape: str, rng: np.random.Generator) -> Superquadric:
    """A superquadric of the given shape standing on a table at z = 0.95 m, at a random yaw."""
    sizes = rng.permutation([0.03, 0.05, 0.08]) * rng.uniform(0.9, 1.1, 3)
    if shape == "cylinder":
        sizes[1] = sizes[0]
    yaw = Rotation.from_euler("z", rng.uniform(0.0, 2.0 * np.pi)).as_matrix()
    return Superquadric(sizes, *SHAPES[shape], [-0.35, 0.0, 0.95 + sizes[2]], yaw)


@pytest.mark.parametrize("shape", SHAPES)
def test_fit_from_a_head_camera_view(shape: str) -> None:
    """Only the surface facing a camera above and behind the object is seen (as in the env).

    The unseen depth is bounded by the cloud's extent: sizes are reported, the visible surface and
    a loose centre bound are asserted.
    """
    rng = np.random.default_rng(20)
    size_errors, centre_errors, surface_errors = [], [], []
    for _ in range(6):
        truth = _standing(shape, rng)
        points = truth.sample_surface(2000, rng)
        camera = np.array([-0.05, 0.0, 1.35]) + rng.normal(scale=0.02, size=3)
        visible = np.sum(truth.normals(points) * (camera - points), axis=1) > 0.0
        cloud = points[visible] + rng.normal(scale=NOISE, size=(int(visible.sum()), 3))
        fit = fit_superquadric(cloud, rng=rng)
        size_errors.append(np.max(np.abs(_matched_sizes(fit, truth) / truth.sizes - 1.0)))
        centre_errors.append(np.linalg.norm(fit.center - truth.center))
        offsets = points[visible] - fit.center
        distance = np.linalg.norm(offsets, axis=1)
        radial = fit.radial_distance(offsets / distance[:, None])
        surface_errors.append(np.median(np.abs(distance - radial)))
    print(
        f"{shape} head-camera view: size error median {100 * np.median(size_errors):.1f} % "
        f"max {100 * max(size_errors):.1f} %, centre error median "
        f"{1000 * np.median(centre_errors):.1f} mm max {1000 * max(centre_errors):.1f} mm, "
        f"visible points off the fitted surface (median) {1000 * max(surface_errors):.2f} mm"
    )
    assert max(surface_errors) < 0.003
    assert max(centre_errors) < 0.02


def test_fit_is_reproducible_with_a_seed() -> None:
    truth = _known("box", np.random.default_rng(5))
    cloud = _noisy_samples(truth, 500, np.random.default_rng(6))
    a = fit_superquadric(cloud, rng=np.random.default_rng(1))
    b = fit_superquadric(cloud, rng=np.random.default_rng(1))
    np.testing.assert_array_equal(a.params, b.params)


def test_fit_stays_within_bounds() -> None:
    rng = np.random.default_rng(7)
    truth = Superquadric([0.003, 0.05, 0.05], 1.0, 1.0, np.zeros(3), np.eye(3))
    fit = fit_superquadric(_noisy_samples(truth, 500, rng), rng=rng)
    assert np.all(fit.sizes >= 0.005 - 1e-9)
    assert 0.1 <= fit.e1 <= 2.0 and 0.1 <= fit.e2 <= 2.0


@pytest.mark.parametrize(
    ("points", "message"),
    [
        (np.zeros((100, 2)), r"shape \(N, 3\)"),
        (np.zeros((5, 3)), "at least 10 finite points"),
        (np.full((50, 3), np.nan), "at least 10 finite points"),
    ],
)
def test_fit_rejects_bad_clouds(points: np.ndarray, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        fit_superquadric(points)


def test_fit_rejects_too_small_a_sample() -> None:
    with pytest.raises(ValueError, match="max_points must be at least 10"):
        fit_superquadric(np.random.default_rng(0).normal(size=(50, 3)), max_points=5)


def test_starts_are_the_principal_frames_and_an_upright_one() -> None:
    """Four right-handed start frames; the last has world z as its local z (objects on a table)."""
    cloud = np.random.default_rng(8).normal(scale=[0.05, 0.03, 0.02], size=(500, 3))
    cloud = cloud @ Rotation.from_euler("xyz", [0.5, -0.4, 1.0]).as_matrix().T
    center, frames = _start_frames(cloud)
    np.testing.assert_allclose(center, cloud.mean(axis=0))
    assert len(frames) == 4
    for frame in frames:
        np.testing.assert_allclose(frame.T @ frame, np.eye(3), atol=1e-12)
        assert np.linalg.det(frame) == pytest.approx(1.0)
    np.testing.assert_allclose(frames[3][:, 2], [0.0, 0.0, 1.0])
