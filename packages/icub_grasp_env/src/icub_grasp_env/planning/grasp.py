"""Grasp poses of the hand frame on a superquadric (docs/task.md section 3).

After Vezzani et al. 2017. World frame conventions (docs/task.md section 2): the robot stands at
the origin facing -x, z up, so its right side is towards +y; objects lie on a table in front of it
(x < 0).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from icub_grasp_env.planning.superquadric import Superquadric

_AXES = {"+x": 0, "-x": 0, "+y": 1, "-y": 1, "+z": 2, "-z": 2}


def axis_vector(name: str) -> np.ndarray:
    """Unit vector of a signed axis name: "+x", "-x", "+y", "-y", "+z", "-z" ("z" means "+z")."""
    key = name if name[:1] in "+-" else "+" + name
    if key not in _AXES:
        raise ValueError(f"axis must be one of {sorted(_AXES)}, got {name!r}")
    vec = np.zeros(3)
    vec[_AXES[key]] = 1.0 if key[0] == "+" else -1.0
    return vec


def _unit(v) -> np.ndarray:
    """v / |v| as a float array."""
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


@dataclass(frozen=True)
class ApproachCone:
    """Allowed directions of the hand's motion towards the object: within half_angle of axis."""

    axis: tuple[float, float, float]
    half_angle_deg: float


# The right hand moving towards -y: it comes from the robot's right of the object, palm to its side.
SIDE_CONE = ApproachCone(axis=(0.0, -1.0, 0.0), half_angle_deg=45.0)
# Moving away from the robot and down: the hand comes over the object's near, upper edge.
FRONT_TOP_CONE = ApproachCone(axis=(-np.sqrt(0.5), 0.0, -np.sqrt(0.5)), half_angle_deg=30.0)
DEFAULT_CONES = (SIDE_CONE, FRONT_TOP_CONE)


HEIGHT_ALLOWANCE = 0.03
"""How high (m) above the superquadric centre a grasp may hold the object before the `height`
cost counts: the fingers still wrap it (a can's side, approached 45 deg down, is 2.4 cm up)."""


@dataclass(frozen=True)
class GraspScoreWeights:
    """Weights of the grasp cost terms (each term lies in [0, 1]; the score is minus their sum)."""

    normal: float = 1.0  # 1 - cos(angle between the approach and the inward surface normal)
    width: float = 1.0  # the object's width across the fingers / max_width
    cone: float = 0.5  # angle from the nearest cone axis / that cone's half angle
    finger: float = 0.5  # (1 - cos(angle between the fingers and finger_direction)) / 2
    standoff: float = 0.2  # palm-to-surface distance / the largest standoff tried
    height: float = 2.0  # (surface point height above the centre - height_allowance) / max_width


@dataclass(frozen=True)
class GraspPose:
    """A pose of the hand frame (r_hand_dh_frame): position (3,), rotation 3x3 (world from hand).

    `axis_point` is the hand-frame point that the approach line runs through (along
    `approach_axis`): the object centre lies on that line at the grasp. It is the origin unless
    the planner puts the object off the palm centre (between thumb and fingers); the env's
    alignment reward measures the centre's distance from this same line.
    """

    position: np.ndarray
    rotation: np.ndarray
    score: float
    approach_axis: str = "+z"  # the hand-frame axis that points from the palm to the object
    axis_point: np.ndarray = field(default_factory=lambda: np.zeros(3))

    @property
    def approach(self) -> np.ndarray:
        """World unit vector of the approach axis (from the palm towards the object)."""
        return self.rotation @ axis_vector(self.approach_axis)


def pregrasp_pose(grasp: GraspPose, distance: float) -> GraspPose:
    """The grasp pose moved `distance` metres back along its approach axis, same orientation."""
    return GraspPose(
        grasp.position - distance * grasp.approach,
        grasp.rotation,
        grasp.score,
        grasp.approach_axis,
        grasp.axis_point,
    )


def _cone_directions(cone: ApproachCone, n: int, rng: np.random.Generator) -> np.ndarray:
    """The cone's axis and n directions drawn uniformly inside the cone."""
    axis = _unit(cone.axis)
    cos_t = rng.uniform(np.cos(np.deg2rad(cone.half_angle_deg)), 1.0, size=n)
    phi = rng.uniform(0.0, 2.0 * np.pi, size=n)
    e1, e2 = _perpendicular_basis(axis[None, :])
    sin_t = np.sqrt(1.0 - cos_t**2)
    dirs = cos_t[:, None] * axis + sin_t[:, None] * (
        np.cos(phi)[:, None] * e1 + np.sin(phi)[:, None] * e2
    )
    return np.vstack([axis, dirs])


def _perpendicular_basis(d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors (M, 3) each, perpendicular to the unit vectors d (M, 3) and each other."""
    helper = np.where(np.abs(d[:, 2:3]) < 0.9, [[0.0, 0.0, 1.0]], [[1.0, 0.0, 0.0]])
    e1 = np.cross(helper, d)
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    return e1, np.cross(d, e1)


def _cone_cost(dirs: np.ndarray, cones: tuple[ApproachCone, ...]) -> np.ndarray:
    """Angle to the nearest containing cone's axis / its half angle; inf outside every cone."""
    cost = np.full(len(dirs), np.inf)
    for cone in cones:
        angle = np.rad2deg(np.arccos(np.clip(dirs @ _unit(cone.axis), -1.0, 1.0)))
        rel = angle / cone.half_angle_deg
        cost = np.where(rel <= 1.0 + 1e-9, np.minimum(cost, rel), cost)
    return cost


def _cos_angles(rotations: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """Cosines of the angles of the rotations (..., 3, 3) from `reference`: (tr(A^T B) - 1) / 2."""
    cos = 0.5 * (np.einsum("...ij,ij->...", rotations, reference) - 1.0)
    return np.clip(cos, -1.0, 1.0)


def _approach_directions(
    sq: Superquadric, cones: tuple[ApproachCone, ...], n: int, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """Candidate approach directions inside the cones (M, 3) and their cone costs (M,)."""
    principal = np.vstack([sq.rotation.T, -sq.rotation.T])
    dirs = np.vstack([principal] + [_cone_directions(c, n, rng) for c in cones])
    cost = _cone_cost(dirs, cones)
    inside = np.isfinite(cost)
    return dirs[inside], cost[inside]


def _hand_rotations(
    dirs: np.ndarray, fingers: np.ndarray, a_loc: np.ndarray, f_loc: np.ndarray
) -> np.ndarray:
    """Rotations (M, K, 3, 3) taking the hand axes a_loc, f_loc to the world dirs, fingers."""
    d_b = np.broadcast_to(dirs[:, None, :], fingers.shape)
    world_basis = np.stack([d_b, fingers, np.cross(d_b, fingers)], axis=-1)
    hand_basis = np.stack([a_loc, f_loc, np.cross(a_loc, f_loc)], axis=1)
    return world_basis @ hand_basis.T


def plan_grasps(
    sq: Superquadric,
    *,
    table_height: float,
    approach_axis: str = "+z",
    finger_axis: str = "+x",
    cones: tuple[ApproachCone, ...] = DEFAULT_CONES,
    finger_direction: tuple[float, float, float] = (-1.0, 0.0, 0.0),
    standoffs: tuple[float, ...] = (0.005, 0.015, 0.025),
    table_margin: float = 0.01,
    hand_points: np.ndarray | None = None,
    max_width: float = 0.1,
    height_allowance: float = HEIGHT_ALLOWANCE,
    n_candidates: int = 64,
    n_rolls: int = 12,
    weights: GraspScoreWeights = GraspScoreWeights(),
    rng: np.random.Generator | None = None,
    max_candidates: int = 1,
    min_separation_deg: float = 20.0,
) -> list[GraspPose]:
    """Up to `max_candidates` feasible hand poses that grasp `sq`, best score first (none: []).

    Hand frame: `approach_axis` is its axis from the palm towards the object, `finger_axis` the
    one along the fingers (wrist to fingertips); both signed axis names ("+z", "-x", ...).
    Candidates: approach directions d (the cone axes, the superquadric's principal directions
    inside a cone, and `n_candidates` random directions per cone) x `n_rolls` finger directions
    around d x `standoffs`. The approach axis passes through the superquadric centre; the palm
    sits `standoff` metres before the surface point where that axis enters the superquadric.
    Feasible: every hand point (hand frame, m; default the palm origin, 6 cm along the fingers,
    4 cm back to the wrist, 3 cm to either side) is outside the superquadric and at least
    `table_margin` above `table_height`. Best: the highest score, minus the weighted sum of the
    GraspScoreWeights terms (facing the surface squarely, a narrow width for the fingers to wrap,
    with `max_width` (m) scoring 1, close to a cone axis, fingers along `finger_direction`, a
    small standoff, and the palm-side surface point no more than `height_allowance` (m) above the
    centre: a hand coming down on a tall object holds it by its top, its weight hanging below the
    fingers, and it pivots out of the hand in the lift). After the best, each next pose is the
    best one whose orientation is at least `min_separation_deg` from every pose already taken,
    so a caller whose arm cannot reach one finds a different hand orientation next (the first is
    `plan_grasp`'s pose).
    """
    if max_candidates < 1:
        raise ValueError(f"max_candidates must be at least 1, got {max_candidates}")
    if not cones:
        raise ValueError("cones is empty: give at least one ApproachCone")
    if not standoffs or min(standoffs) < 0.0:
        raise ValueError(f"standoffs must be non-negative and not empty, got {standoffs}")
    rng = np.random.default_rng(0) if rng is None else rng
    a_loc, f_loc = axis_vector(approach_axis), axis_vector(finger_axis)
    if abs(a_loc @ f_loc) > 0.5:
        raise ValueError(
            f"approach_axis {approach_axis!r} and finger_axis {finger_axis!r} must be "
            "different axes"
        )
    if hand_points is None:
        w_loc = np.cross(a_loc, f_loc)
        hand_points = np.array(
            [np.zeros(3), 0.06 * f_loc, -0.04 * f_loc, 0.03 * w_loc, -0.03 * w_loc]
        )
    hand_points = np.atleast_2d(np.asarray(hand_points, dtype=float))

    # approach directions (M) and the palm-side surface point of each
    dirs, cone_cost = _approach_directions(sq, cones, n_candidates, rng)
    surface = sq.center - sq.radial_distance(-dirs)[:, None] * dirs
    normal_cost = 1.0 - np.clip(-np.sum(sq.normals(surface) * dirs, axis=1), 0.0, 1.0)
    height_cost = np.maximum(surface[:, 2] - sq.center[2] - height_allowance, 0.0) / max_width

    # finger directions (M, K) around each approach direction
    e1, e2 = _perpendicular_basis(dirs)
    roll = np.linspace(0.0, 2.0 * np.pi, n_rolls, endpoint=False)
    fingers = np.cos(roll)[None, :, None] * e1[:, None] + np.sin(roll)[None, :, None] * e2[:, None]
    along = fingers @ sq.sample_surface(400, rng).T  # (M, K, samples)
    width_cost = (along.max(axis=2) - along.min(axis=2)) / max_width
    finger_cost = 0.5 * (1.0 - fingers @ _unit(finger_direction))
    rotations = _hand_rotations(dirs, fingers, a_loc, f_loc)

    # standoffs (M, K, L): positions, and the hand points (M, K, L, P) in the world
    standoff = np.asarray(standoffs, dtype=float)
    positions = np.broadcast_to(
        surface[:, None, None, :] - standoff[None, None, :, None] * dirs[:, None, None, :],
        (*fingers.shape[:2], len(standoff), 3),
    )
    offsets = np.einsum("mkij,pj->mkpi", rotations, hand_points)
    points = (positions[:, :, :, None, :] + offsets[:, :, None, :, :]).reshape(-1, 3)
    with np.errstate(over="ignore"):
        clear = (sq.inside_outside(points) >= 1.0) & (points[:, 2] >= table_height + table_margin)
    feasible = clear.reshape((*positions.shape[:3], len(hand_points))).all(axis=3)
    cost = (
        weights.normal * normal_cost[:, None, None]
        + weights.height * height_cost[:, None, None]
        + weights.width * width_cost[:, :, None]
        + weights.cone * cone_cost[:, None, None]
        + weights.finger * finger_cost[:, :, None]
        + weights.standoff * (standoff / max(standoff.max(), 1e-9))[None, None, :]
    )
    cost = np.where(feasible, cost, np.inf)
    best_standoff = np.argmin(cost, axis=2).ravel()  # (M K): the first of equal costs
    remaining = np.min(cost, axis=2).ravel()  # per orientation; inf once taken or too close
    flat_rotations = rotations.reshape(-1, 3, 3)
    cos_separation = np.cos(np.deg2rad(min_separation_deg))
    grasps: list[GraspPose] = []
    while len(grasps) < max_candidates:
        i = int(np.argmin(remaining))  # the first of equal costs, as a flat argmin
        if not np.isfinite(remaining[i]):
            break
        m, k, s = *np.unravel_index(i, cost.shape[:2]), best_standoff[i]
        grasps.append(
            GraspPose(
                positions[m, k, s].copy(),
                rotations[m, k].copy(),
                -float(cost[m, k, s]),
                approach_axis,
            )
        )
        remaining[_cos_angles(flat_rotations, rotations[m, k]) > cos_separation] = np.inf
    return grasps


def plan_grasp(sq: Superquadric, **options: Any) -> GraspPose | None:
    """The best-scoring hand pose that grasps `sq`, or None when no candidate is feasible.

    Takes the keyword arguments of `plan_grasps` (but `max_candidates`); see it for the model.
    """
    grasps = plan_grasps(sq, **options)
    return grasps[0] if grasps else None
