"""Grasp planners behind one small interface: points in, a grasp pose and a centre out."""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np

from icub_grasp_env.planning import GraspPose, fit_superquadric, plan_grasp
from icub_grasp_env.planning.grasp import DEFAULT_CONES

RIGHT_HAND_POINTS = np.array(
    [
        [0.0, 0.0, 0.0],  # palm centre (r_hand_dh_frame)
        [-0.05, -0.033, 0.009],  # palm front corners
        [-0.05, 0.033, 0.009],
        [0.03, -0.033, 0.009],
        [0.03, 0.033, 0.009],
        [0.09, -0.022, 0.0],  # index and little fingertips, fingers open
        [0.078, 0.022, 0.0],
        [-0.015, -0.03, 0.04],  # the opposed thumb, middle and tip
        [-0.014, -0.03, 0.082],
    ]
)
"""Points of the open right hand in its r_hand_dh_frame (m): none may enter the object."""

GRASP_OFFSET = (0.025, -0.03, 0.0)
"""Where the object centre sits in the hand frame at the grasp, off the approach axis: 4 cm along
the fingers from the opposed thumb (hand x = -0.015, y = -0.03 m), so the thumb passes beside the
object, not into it, and the curling fingers press it against the thumb (chosen by trials of the
scripted demonstrations)."""

ICUB_RIGHT_HAND: dict[str, Any] = {
    "cones": DEFAULT_CONES,  # right hand (robot right = +y) moving along -y, or front-top
    "hand_points": RIGHT_HAND_POINTS,
    "standoffs": (0.005, 0.015, 0.03),
}
"""plan_grasp options for the iCub's right hand here (world: robot at the origin facing -x)."""


@runtime_checkable
class GraspPlanner(Protocol):
    """Plans a hand pose from the object's point cloud (world frame); None when none is found."""

    def plan(
        self, points: np.ndarray, table_height: float, rng: np.random.Generator
    ) -> tuple[GraspPose, np.ndarray] | None:
        """The grasp pose of the `r_hand_dh_frame` and the estimated object centre (3,)."""
        ...


class SuperquadricPlanner:
    """Vezzani et al. 2017: fit a superquadric to the cloud, then a grasp pose on its surface.

    `plan_grasp` puts the approach axis through the superquadric centre; the returned pose is
    then moved in the hand frame so that the centre sits at `grasp_offset` (the hand points are
    checked for collision at the moved pose). Other keywords override ICUB_RIGHT_HAND.
    """

    def __init__(
        self, grasp_offset: tuple[float, float, float] = GRASP_OFFSET, **plan_options: Any
    ):
        self.offset = np.asarray(grasp_offset, dtype=np.float64)
        options = {**ICUB_RIGHT_HAND, **plan_options}
        options["hand_points"] = np.asarray(options["hand_points"]) - self.offset
        self.plan_options = options

    def plan(
        self, points: np.ndarray, table_height: float, rng: np.random.Generator
    ) -> tuple[GraspPose, np.ndarray] | None:
        """Fit on ~100 points drawn with `rng`; the superquadric's centre is the object estimate."""
        superquadric = fit_superquadric(points, rng=rng)
        grasp = plan_grasp(superquadric, table_height=table_height, rng=rng, **self.plan_options)
        if grasp is None:
            return None
        shifted = GraspPose(
            grasp.position - grasp.rotation @ self.offset,
            grasp.rotation,
            grasp.score,
            grasp.approach_axis,
        )
        return shifted, superquadric.center


PLANNERS: dict[str, type] = {"superquadrics": SuperquadricPlanner}
"""Planner names accepted by the env's `grasp_planner` argument."""
