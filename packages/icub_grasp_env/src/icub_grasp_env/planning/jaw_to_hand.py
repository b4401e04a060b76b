"""A parallel-jaw grasp (VGN's) as poses of the iCub's right hand frame (`r_hand_dh_frame`).

The hand's thumb opposes its fingers along the hand x axis (wrist to fingertips: the thumb
stands out of the palm at the wrist side, the fingers curl onto the far side), and its palm
normal, hand z, faces the object. So a jaw grasp becomes two hand poses, hand z along the jaw's
approach and hand x along its closing axis, either way round: the thumb and the fingers close
on the two faces the jaws would have held. The hand's approach line through the hand-frame
point `offset` (where the superquadric planner puts the object centre, between the thumb and the
fingers) is the jaw's centre line, and the palm stops `standoff` before the point where that
line enters the object, as with superquadrics. A pose counts when every point of the open hand
lies in observed free space and above the table.

A jaw rolled about its closing axis (`rolled`) closes on the same two faces with the palm swung
to one side; the iCub hand, whose fingers curl from the palm, then wraps the object's edge
between those faces instead of pinching it from straight above.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from icub_grasp_env.planning.grasp import GraspPose
from icub_grasp_env.planning.rotations import exp_so3
from icub_grasp_env.planning.vgn_detect import JawGrasp

LINE_RADIUS = 0.01  # m: object points this close to the jaw's centre line give its surface
REACH = (-0.02, 0.06)  # m: VGN's palm from the surface, along the approach (its fingers: 5 cm)
FINGER_MIDDLE = 0.025  # m along the approach from VGN's palm: the middle of its 5 cm fingers


def hand_rotations(jaws: list[JawGrasp]) -> np.ndarray:
    """Hand orientations (N, 2, 3, 3), world from hand, of N jaws: hand x along +jaw, then -jaw."""
    jaw = np.array([g.jaw_axis for g in jaws]).reshape(-1, 3)
    approach = np.array([g.approach for g in jaws]).reshape(-1, 3)
    side = np.cross(approach, jaw)
    return np.stack(
        [np.stack([jaw, side, approach], axis=2), np.stack([-jaw, -side, approach], axis=2)],
        axis=1,
    )


def rolled(jaw: JawGrasp, angle: float) -> JawGrasp:
    """`jaw` turned by `angle` (rad, right-handed about +closing axis) through the middle of its
    fingers: the jaws meet the same faces at the same points; the approach tilts."""
    rotation = exp_so3(angle * jaw.jaw_axis) @ jaw.rotation
    pivot = jaw.position + FINGER_MIDDLE * jaw.approach
    return JawGrasp(pivot - FINGER_MIDDLE * rotation[:, 2], rotation, jaw.width, jaw.quality)


def surface_depth(jaw: JawGrasp, object_points: np.ndarray) -> float | None:
    """Distance along the approach from the jaw's palm to the object's first point on its centre
    line; None when no object point lies near the line within VGN's reach (a grasp of something
    else, such as the table's edge)."""
    rel = object_points - jaw.position
    along = rel @ jaw.approach
    across_sq = np.einsum("ij,ij->i", rel, rel) - along**2
    near = along[(across_sq < LINE_RADIUS**2) & (along > REACH[0] - LINE_RADIUS)]
    if len(near) == 0 or not REACH[0] <= near.min() <= REACH[1]:
        return None
    return float(near.min())


def place_hand(
    jaw: JawGrasp,
    rotation: np.ndarray,
    depth: float,
    is_free: Callable[[np.ndarray], np.ndarray],
    table_height: float,
    hand_points: np.ndarray,
    offset: np.ndarray,
    standoffs: tuple[float, ...],
    table_margin: float = 0.01,
) -> GraspPose | None:
    """The hand pose of orientation `rotation` at its smallest clear standoff, or None.

    `depth`: the jaw's `surface_depth`; `hand_points` (P, 3): points of the open hand in its
    frame; `is_free(points)`: True where a world point is clear of the object; `offset`: the
    hand-frame point the jaw's centre line passes through. The pose's score is the jaw's
    quality, its axis point `offset`.
    """
    offset = np.asarray(offset, dtype=np.float64)
    surface = jaw.position + depth * jaw.approach
    for standoff in sorted(standoffs):
        position = surface - standoff * jaw.approach - rotation @ offset
        points = position + hand_points @ rotation.T
        if np.all(points[:, 2] >= table_height + table_margin) and np.all(is_free(points)):
            return GraspPose(position, rotation, jaw.quality, "+z", offset.copy())
    return None
