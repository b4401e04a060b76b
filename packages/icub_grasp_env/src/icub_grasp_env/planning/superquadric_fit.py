"""Superquadric fit to an object point cloud: bounded least squares (docs/task.md section 3)."""

from __future__ import annotations

import numpy as np
from scipy.optimize import least_squares

from icub_grasp_env.planning.rotations import exp_so3, left_jacobian_so3
from icub_grasp_env.planning.superquadric import (
    Superquadric,
    inside_outside_terms,
    safe_coordinates,
)

MIN_SIZE = 0.005  # m, smallest half size the fit may return
MAX_SIZE = 0.5  # m, largest half size the fit may return
EXPONENT_BOUNDS = (0.1, 2.0)  # e1, e2: 0.1 is box-like, 1 ellipsoid, 2 octahedron-like
INITIAL_EXPONENTS = 1.0
MIN_POINTS = 10
SHAPE_POINTS = 5000  # at most this many points set the principal axes, extents and bounds
FIT_POINTS = 400  # default `max_points`: the points of the final, converged fit
START_POINTS = 100  # the first this many of them choose among the starts
START_NFEV = 12  # evaluations each start gets on START_POINTS; the lowest cost goes on
MAX_NFEV = 200
SIZE_ALLOWANCE = 0.002  # m, noise allowance of a half size over the cloud's half extent


class SuperquadricResiduals:
    """The residuals sqrt(l1 l2 l3) (F^e1 - 1) of a point cloud, and their analytic Jacobian.

    The squared residuals sum to N times the fit's cost. The optimiser vector is
    x = [l1, l2, l3, e1, e2, centre (3), w (3)] with orientation R = exp([w]x) R0: a rotation
    vector around the initial axes R0, because ZYZ angles are singular at the upright pose most
    resting objects take. The terms of the last x are kept for the Jacobian call that follows.
    """

    def __init__(self, points: np.ndarray, r0: np.ndarray) -> None:
        """Hold the points (N, 3) and the initial orientation r0 (3x3)."""
        self.points, self.r0 = points, r0
        self._x: np.ndarray | None = None

    def rotation(self, x: np.ndarray) -> np.ndarray:
        """The orientation R = exp([w]x) R0 of the optimiser vector x."""
        return exp_so3(x[8:11]) @ self.r0

    def _update(self, x: np.ndarray) -> None:
        """Compute the local points and inside-outside terms at x, unless x is the last one."""
        if self._x is not None and np.array_equal(x, self._x):
            return
        self._x = x.copy()
        self._rot = self.rotation(x)
        self._delta = self.points - x[5:8]
        self._local = self._delta @ self._rot
        self._terms = inside_outside_terms(self._local, x[0:3], x[3], x[4])
        self._g = np.exp(x[3] * self._terms.log_f)  # G = F^e1
        self._scale = np.sqrt(np.prod(x[0:3]))

    def residuals(self, x: np.ndarray) -> np.ndarray:
        """Residuals (N,) at x."""
        self._update(x)
        return self._scale * (self._g - 1.0)

    def jacobian(self, x: np.ndarray) -> np.ndarray:
        """Analytic Jacobian (N, 11) of `residuals` at x."""
        self._update(x)
        t, g, scale, sizes = self._terms, self._g, self._scale, x[0:3]
        beta, delta = 1.0 - t.alpha, 1.0 - t.gamma
        # dG / d ln|q_k / l_k| for k = x, y, z
        d_log = 2.0 * g[:, None] * np.stack([t.gamma * t.alpha, t.gamma * beta, delta], axis=1)
        jac = np.empty((len(g), 11))
        jac[:, 0:3] = scale * (0.5 * (g - 1.0)[:, None] / sizes - d_log / sizes)
        jac[:, 3] = scale * g * (t.log_f - t.gamma * t.big_a - delta * t.big_b)
        jac[:, 4] = scale * g * t.gamma * (t.s - t.alpha * t.a - beta * t.b)
        world_grad = (d_log / safe_coordinates(self._local)) @ self._rot.T  # R dG/dq
        jac[:, 5:8] = -scale * world_grad
        # dq/dw = R^T [p - c]x J_l(w), so dG/dw = (world_grad x (p - c))^T J_l(w)
        d = self._delta
        cross = np.stack(
            [
                world_grad[:, 1] * d[:, 2] - world_grad[:, 2] * d[:, 1],
                world_grad[:, 2] * d[:, 0] - world_grad[:, 0] * d[:, 2],
                world_grad[:, 0] * d[:, 1] - world_grad[:, 1] * d[:, 0],
            ],
            axis=1,
        )
        jac[:, 8:11] = scale * cross @ left_jacobian_so3(x[8:11])
        return jac


def _start_frames(points: np.ndarray) -> tuple[np.ndarray, list[np.ndarray]]:
    """Barycentre and four right-handed start frames: the three principal frames, each with
    another axis as local z, and an upright one (local z = world z, x the main horizontal axis).

    A partial view's principal axes can all lie 37 degrees or more off a standing can's axis;
    the upright frame starts the objects standing on a table (world z up) near their axis.
    """
    center = points.mean(axis=0)
    _, vecs = np.linalg.eigh(np.cov((points - center).T))
    frames = []
    for z in range(3):
        x_axis, y_axis = vecs[:, (z + 1) % 3], vecs[:, (z + 2) % 3]
        frames.append(np.stack([x_axis, y_axis, np.cross(x_axis, y_axis)], axis=1))
    _, flat = np.linalg.eigh(np.cov((points - center)[:, :2].T))
    x_axis, up = np.array([flat[0, 1], flat[1, 1], 0.0]), np.array([0.0, 0.0, 1.0])
    frames.append(np.stack([x_axis, np.cross(up, x_axis), up], axis=1))
    return center, frames


def _half_extents(cloud: np.ndarray, center: np.ndarray, rot: np.ndarray) -> np.ndarray:
    """Half the cloud's extent along each axis (column) of rot."""
    local = (cloud - center) @ rot
    return 0.5 * (local.max(axis=0) - local.min(axis=0))


def _bounds(
    box: tuple[np.ndarray, np.ndarray], half_extents: np.ndarray, extent: float
) -> tuple[np.ndarray, np.ndarray]:
    """Bounds of x: half sizes in [MIN_SIZE, the cloud's half extents + SIZE_ALLOWANCE] (at most
    MAX_SIZE), exponents in EXPONENT_BOUNDS, the centre within the cloud's box grown by `extent`.

    The upper size bounds keep a partial view from growing into the side the camera cannot see:
    with noise, the cost falls as an unseen half size grows (residuals scale as noise / size,
    the volume factor only as sqrt(size)), and it has no term for surface where no point was seen.
    """
    size_max = np.clip(half_extents + SIZE_ALLOWANCE, 2 * MIN_SIZE, MAX_SIZE)
    lower = np.concatenate(
        [[MIN_SIZE] * 3, [EXPONENT_BOUNDS[0]] * 2, box[0] - extent, [-np.inf] * 3]
    )
    upper = np.concatenate([size_max, [EXPONENT_BOUNDS[1]] * 2, box[1] + extent, [np.inf] * 3])
    return lower, upper


def _solve(problem: SuperquadricResiduals, x0: np.ndarray, bounds, max_nfev: int):
    """One bounded trust-region-reflective least-squares run from x0."""
    return least_squares(
        problem.residuals,
        np.clip(x0, bounds[0] + 1e-9, bounds[1] - 1e-9),
        jac=problem.jacobian,
        bounds=bounds,
        method="trf",
        x_scale="jac",
        max_nfev=max_nfev,
    )


def _best_start(
    points: np.ndarray, cloud: np.ndarray, box: tuple[np.ndarray, np.ndarray], extent: float
) -> tuple[SuperquadricResiduals, np.ndarray]:
    """Run each start for START_NFEV evaluations, return the problem and solution of lowest cost.

    Every start runs (ranked after 8 evaluations, a can's upright start lost to a lying one that
    converged at 60 times its cost); the budget cuts the slow box-like starts of a non-convex
    object (the drill), which took up to 200 evaluations each to converge.
    """
    center, frames = _start_frames(cloud)
    runs = []
    for k, r0 in enumerate(frames):
        problem = SuperquadricResiduals(points, r0)
        half = _half_extents(cloud, center, r0)
        x0 = np.concatenate([half, [INITIAL_EXPONENTS] * 2, center, np.zeros(3)])
        result = _solve(problem, x0, _bounds(box, half, extent), START_NFEV)
        runs.append((result.cost, k, problem, result.x))
    _, _, problem, x = min(runs, key=lambda run: run[:2])
    return problem, x


def fit_superquadric(
    points: np.ndarray, *, max_points: int = FIT_POINTS, rng: np.random.Generator | None = None
) -> Superquadric:
    """Fit a superquadric to an object point cloud (N, 3), world frame, metres.

    Minimises (l1 l2 l3 / N) sum (F(p)^e1 - 1)^2 (docs/task.md section 3) by bounded least squares
    (scipy "trf", analytic Jacobian) on at most `max_points` randomly chosen points. It starts
    from the barycentre and the half extents (of up to 5000 points) along four frames: each
    principal axis as the local z axis (the e1 axis, e.g. a cylinder's axis), and world z; each
    start runs for 12 evaluations on the first 100 of the chosen points, and the one of lowest
    cost runs on all of them to convergence, its sizes bounded by the cloud's half extents along
    the axes it found (a partial view's principal axes can be skewed).
    Why 400 points, not the paper's ~100: on 100, another sample of the same head-camera cloud
    moved the centre by up to 2 cm (a mustard bottle fitted 128 mm high, true 191); on 400, the
    centres of the box and can proxies stay within 3 mm. Starting on 100 keeps the time that of
    the former fit on 100 (about 40 ms).
    Bounds: half sizes in [0.5 cm, min(50 cm, the cloud's half extent along the start's axes
    + 2 mm)], e1 and e2 in [0.1, 2.0], centre within the cloud's bounding box grown by its largest
    extent.
    """
    points = np.asarray(points, dtype=float)
    if points.ndim != 2 or points.shape[1] != 3:
        raise ValueError(f"points must have shape (N, 3), got {points.shape}")
    if len(points) < MIN_POINTS or not np.all(np.isfinite(points)):
        raise ValueError(
            f"need at least {MIN_POINTS} finite points to fit a superquadric, got {len(points)}; "
            "check the object's segmentation mask"
        )
    if max_points < MIN_POINTS:
        raise ValueError(f"max_points must be at least {MIN_POINTS}, got {max_points}")
    rng = np.random.default_rng(0) if rng is None else rng
    order = rng.permutation(len(points))
    cloud = points[order[:SHAPE_POINTS]]  # sets the start and the bounds
    points = points[order[:max_points]]  # enters the cost
    box = (cloud.min(axis=0), cloud.max(axis=0))
    extent = float(np.max(box[1] - box[0]))
    problem, x = _best_start(points[:START_POINTS], cloud, box, extent)
    # converge on all the points, the sizes bounded by the cloud's half extents along the
    # fitted axes, which a partial view's principal axes can miss
    rot = problem.rotation(x)
    bounds = _bounds(box, _half_extents(cloud, x[5:8], rot), extent)
    problem = SuperquadricResiduals(points, rot)
    x = _solve(problem, np.concatenate([x[0:8], np.zeros(3)]), bounds, MAX_NFEV).x
    rot = problem.rotation(x)
    return Superquadric(x[0:3].copy(), x[3], x[4], x[5:8].copy(), rot)
