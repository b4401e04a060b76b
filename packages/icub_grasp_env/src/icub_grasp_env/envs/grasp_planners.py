"""Grasp planners behind one small interface: points in, a grasp pose and a centre out."""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np

from icub_grasp_env.planning import GraspPose, fit_superquadric
from icub_grasp_env.planning.grasp import DEFAULT_CONES, plan_grasps
from icub_grasp_env.robot.description import ICUB

RIGHT_HAND_POINTS = np.array(ICUB.open_hand_points)
"""The open hand's points (`RobotDescription.open_hand_points`), as plan_grasp takes them."""

GRASP_OFFSET = (0.03, -0.03, 0.0)
"""Where the object centre sits in the hand frame at the grasp, off the palm centre: 4.5 cm along
the fingers from the opposed thumb (hand x = -0.015, y = -0.03 m), so the thumb passes beside the
object, not into it, and the curling fingers press it against the thumb. Chosen by the scripted
demonstrations (demonstrations.py defaults) on seeds 0-19, lifts of 20 for the built-in sugar box
/ tomato soup can / mustard bottle: x = 0.025 gave 10 / 17 / 13 (the thumb knocks the box over
on the approach), 0.03 gave 12 / 19 / 12, 0.035 gave 14 / 20 / 10 but leaves the arm no reachable
grasp of the power drill in 2 of 20 single-placement resets (test_env_reset allows 1). With the
grasp-physics changes (motors bounded at 0.07 N m, stiff contacts), seeds 100-109 lifted
7 / 10 / 9 of 10 at this offset and 1 / 1 / 4 at (0, 0, 0). The pose carries it as
`GraspPose.axis_point`."""

ICUB_RIGHT_HAND: dict[str, Any] = {
    "cones": DEFAULT_CONES,  # right hand (robot right = +y) moving along -y, or front-top
    "hand_points": RIGHT_HAND_POINTS,
    "standoffs": (0.005, 0.015, 0.03),
}
"""plan_grasp options for the iCub's right hand here (world: robot at the origin facing -x)."""

MAX_CANDIDATES = 24
"""Grasp poses of distinct hand orientations offered per plan: when the arm cannot reach the best
one (the cones hold orientations the wrist cannot turn to), the reset tries the next."""

MAX_ADVANCE = 0.06
"""The most (m) a planned palm moves on along its approach to reach the cloud (`palm_advance`).

With the `GraspScoreWeights.height` term, the scripted lifts of the power drill (seeds 0-49,
benchmarks/grasp_physics.py) went from 0.32 / 0.24 (proxy / scan) to 0.52 / 0.52; 0 turns the
advance off."""

ADVANCE_TUBE = 0.02
"""Radius (m) around the approach line within which cloud points count for `palm_advance`."""


def palm_advance(
    grasp: GraspPose, points: np.ndarray, standoff: float, max_advance: float, tube: float
) -> float:
    """How far (m) the palm at `grasp` may move on along its approach before the cloud surface.

    The cloud points within `tube` of the approach line (through the palm origin) that lie
    ahead of the palm: the nearest of them, less `standoff`, clipped to [0, max_advance]; 0 when
    none lies in the tube. A superquadric fitted to a non-convex object (a T-shaped drill) has
    faces where the object is not: a palm planned before such a face stops short of the object.
    """
    if max_advance <= 0.0 or len(points) == 0:
        return 0.0
    rel = np.asarray(points, dtype=np.float64) - grasp.position
    along = rel @ grasp.approach
    perp = np.linalg.norm(rel - along[:, None] * grasp.approach, axis=1)
    near = along[(perp < tube) & (along > 0.0)]
    if len(near) == 0:
        return 0.0
    return float(np.clip(near.min() - standoff, 0.0, max_advance))


@runtime_checkable
class GraspPlanner(Protocol):
    """Plans a hand pose from the object's point cloud (world frame); None when none is found.

    A planner may also offer `plan_candidates(points, table_height, rng)`: several poses, best
    first, and the centre; the reset then tries the next pose when the arm cannot reach one.
    """

    def plan(
        self, points: np.ndarray, table_height: float, rng: np.random.Generator
    ) -> tuple[GraspPose, np.ndarray] | None:
        """The grasp pose of the `r_hand_dh_frame` and the estimated object centre (3,)."""
        ...


@runtime_checkable
class ViewGraspPlanner(Protocol):
    """Plans from depth views of the scene (the head camera's and others it renders itself).

    `views` is an `envs.views.SceneViews` of the settled scene, `points` the head camera's object
    cloud (world frame). Returns poses best first and the estimated object centre, or None.
    """

    def plan_views(
        self, views: Any, points: np.ndarray, table_height: float, rng: np.random.Generator
    ) -> tuple[list[GraspPose], np.ndarray] | None:
        """Grasp poses of the `r_hand_dh_frame`, best first, and the object centre (3,)."""
        ...


def grasp_candidates(
    planner: GraspPlanner, points: np.ndarray, table_height: float, rng: np.random.Generator
) -> tuple[list[GraspPose], np.ndarray] | None:
    """Grasp poses, best first, and the centre: `plan_candidates` where the planner has it."""
    if hasattr(planner, "plan_candidates"):
        return planner.plan_candidates(points, table_height, rng)
    planned = planner.plan(points, table_height, rng)
    return None if planned is None else ([planned[0]], planned[1])


class SuperquadricPlanner:
    """Vezzani et al. 2017: fit a superquadric to the cloud, then a grasp pose on its surface.

    `plan_grasps` puts the approach axis through the superquadric centre; the returned pose is
    then moved in the hand frame so that the centre sits at `grasp_offset` (the hand points are
    checked for collision at the moved pose), and carries that offset as its `axis_point`: its
    approach line runs through the centre, so the alignment reward is 0 at the planned grasp.
    The pose then moves on along its approach by `palm_advance` (at most `max_advance`) where the
    cloud points near the approach line lie deeper than the superquadric's surface, keeping its
    planned standoff, now from the cloud: a superquadric fitted to a non-convex object (the
    T-shaped drill) has faces where the object is not, and a palm stopped before such a face
    closes the fingers on air or on the object's end. The centre stays on the line.
    `plan_candidates` gives up to `max_candidates` poses of distinct orientations, best first;
    `plan` the best. Other keywords override ICUB_RIGHT_HAND.
    """

    def __init__(
        self,
        grasp_offset: tuple[float, float, float] = GRASP_OFFSET,
        max_candidates: int = MAX_CANDIDATES,
        max_advance: float = MAX_ADVANCE,
        advance_tube: float = ADVANCE_TUBE,
        **plan_options: Any,
    ):
        self.offset = np.asarray(grasp_offset, dtype=np.float64)
        self.max_advance, self.advance_tube = float(max_advance), float(advance_tube)
        options = {**ICUB_RIGHT_HAND, "max_candidates": max_candidates, **plan_options}
        options["hand_points"] = np.asarray(options["hand_points"]) - self.offset
        self.plan_options = options

    def plan_candidates(
        self, points: np.ndarray, table_height: float, rng: np.random.Generator
    ) -> tuple[list[GraspPose], np.ndarray] | None:
        """Fit on 400 points drawn with `rng`; the superquadric's centre is the object estimate."""
        superquadric = fit_superquadric(points, rng=rng)
        grasps = plan_grasps(superquadric, table_height=table_height, rng=rng, **self.plan_options)
        if not grasps:
            return None
        shifted = []
        for g in grasps:  # the palm keeps its planned standoff, now from the cloud
            standoff = np.linalg.norm(superquadric.center - g.position) - float(
                superquadric.radial_distance(-g.approach[None, :])[0]
            )
            advance = palm_advance(g, points, standoff, self.max_advance, self.advance_tube)
            shifted.append(
                GraspPose(
                    g.position - g.rotation @ self.offset + advance * g.approach,
                    g.rotation,
                    g.score,
                    g.approach_axis,
                    self.offset.copy(),
                )
            )
        return shifted, superquadric.center

    def plan(
        self, points: np.ndarray, table_height: float, rng: np.random.Generator
    ) -> tuple[GraspPose, np.ndarray] | None:
        """The best of `plan_candidates`."""
        planned = self.plan_candidates(points, table_height, rng)
        return None if planned is None else (planned[0][0], planned[1])


PLANNERS: dict[str, type] = {"superquadrics": SuperquadricPlanner}
"""Planners made without arguments by name; the env's `grasp_planner` also takes "vgn"
(`envs.vgn_planner.VGNPlanner`, which needs its weights file)."""
