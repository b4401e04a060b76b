"""A parallel-jaw grasp as iCub hand poses: thumb-finger axis along the jaw, palm facing the
object, the hand's approach line through its offset point meeting the surface, clear poses only,
and a jaw rolled about its closing axis."""

from __future__ import annotations

import numpy as np
import pytest
from icub_grasp_env.envs.grasp_planners import GRASP_OFFSET, RIGHT_HAND_POINTS
from icub_grasp_env.planning.jaw_to_hand import (
    FINGER_MIDDLE,
    hand_rotations,
    place_hand,
    rolled,
    surface_depth,
)
from icub_grasp_env.planning.vgn_detect import JawGrasp

TABLE = 0.95
TOP = 1.1  # a flat top face at z = 1.1 under a top-down jaw grasp
JAW = JawGrasp(
    position=np.array([-0.35, 0.1, TOP + 0.03]),
    rotation=np.array([[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]]),  # jaw along -x
    width=0.05,
    quality=0.95,
)


def _top_face() -> np.ndarray:
    """Points of a 6 x 6 cm face at z = TOP, 2 mm apart, under the jaw."""
    xs = np.arange(-0.03, 0.0301, 0.002)
    x, y = np.meshgrid(xs, xs)
    return np.stack([x.ravel() - 0.35, y.ravel() + 0.1, np.full(x.size, TOP)], axis=1)


def _outside_box(half: float):
    """is_free of a box of half side `half` under the jaw, its top at TOP, on the table."""

    def is_free(points: np.ndarray) -> np.ndarray:
        rel = np.abs(points[:, :2] - JAW.position[:2])
        return (rel[:, 0] > half) | (rel[:, 1] > half) | (points[:, 2] > TOP)

    return is_free


def test_hand_x_runs_along_the_jaw_and_the_palm_faces_along_the_approach():
    rotations = hand_rotations([JAW])[0]
    assert rotations.shape == (2, 3, 3)
    for rotation in rotations:
        np.testing.assert_allclose(rotation.T @ rotation, np.eye(3), atol=1e-12)
        assert np.linalg.det(rotation) > 0.0
        np.testing.assert_allclose(rotation[:, 2], JAW.approach)  # the palm normal
    np.testing.assert_allclose(rotations[0][:, 0], JAW.jaw_axis)  # thumb to fingers
    np.testing.assert_allclose(rotations[1][:, 0], -JAW.jaw_axis)


def test_the_surface_is_the_first_object_point_on_the_jaw_line_within_its_reach():
    face = _top_face()
    assert surface_depth(JAW, face) == pytest.approx(0.03)
    assert surface_depth(JAW, face + np.array([0.2, 0.0, 0.0])) is None  # nothing near the line
    far = JawGrasp(JAW.position + np.array([0.0, 0.0, 0.1]), JAW.rotation, 0.05, 0.9)
    assert surface_depth(far, face) is None  # 13 cm: beyond VGN's fingers


def test_the_palm_stops_the_standoff_before_the_surface_on_the_line_through_the_offset():
    rotation = hand_rotations([JAW])[0][0]
    pose = place_hand(
        JAW, rotation, 0.03, _outside_box(0.03), TABLE, RIGHT_HAND_POINTS,
        np.array(GRASP_OFFSET), (0.005, 0.015),
    )  # fmt: skip
    assert pose is not None
    on_line = pose.position + rotation @ np.array(GRASP_OFFSET)
    # 5 mm would put the palm's front (9 mm out of the frame) into the face: 15 mm, the next
    np.testing.assert_allclose(on_line, JAW.position + np.array([0.0, 0.0, -0.03 + 0.015]))
    np.testing.assert_allclose(pose.axis_point, GRASP_OFFSET)
    assert pose.score == JAW.quality


def test_a_pose_whose_hand_meets_the_object_or_the_table_is_refused():
    rotation = hand_rotations([JAW])[0][0]
    offset = np.array(GRASP_OFFSET)
    blocked = place_hand(JAW, rotation, 0.03, _outside_box(0.05), TABLE,
                         RIGHT_HAND_POINTS, offset, (0.005, 0.015, 0.03))  # fmt: skip
    assert blocked is None  # the thumb, 4.5 cm from the line and 4-8 cm out of the palm, in it
    low_table = place_hand(JAW, rotation, 0.03, lambda p: np.ones(len(p), bool), TOP + 0.02,
                           RIGHT_HAND_POINTS, offset, (0.005,))  # fmt: skip
    assert low_table is None


def test_a_rolled_jaw_closes_on_the_same_points_with_its_approach_tilted():
    turned = rolled(JAW, np.deg2rad(60.0))
    np.testing.assert_allclose(turned.rotation.T @ turned.rotation, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(turned.jaw_axis, JAW.jaw_axis, atol=1e-12)  # the same two faces
    middle = JAW.position + FINGER_MIDDLE * JAW.approach
    np.testing.assert_allclose(turned.position + FINGER_MIDDLE * turned.approach, middle)
    # right-handed about the closing axis (-x): (-x) cross (-z) = -y, so -z turns towards -y
    np.testing.assert_allclose(turned.approach, [0.0, -np.sin(np.deg2rad(60.0)), -0.5], atol=1e-12)
    assert turned.quality == JAW.quality
