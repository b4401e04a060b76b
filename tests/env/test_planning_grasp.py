"""Grasp poses on superquadrics: on the surface, aimed at the centre, above the table, in cones."""

from __future__ import annotations

import numpy as np
import pytest
from icub_grasp_env.planning import (
    DEFAULT_CONES,
    ApproachCone,
    GraspPose,
    GraspScoreWeights,
    Superquadric,
    plan_grasp,
    pregrasp_pose,
)
from icub_grasp_env.planning.grasp import axis_vector
from scipy.spatial.transform import Rotation

TABLE = 0.95  # m, table-top height of the scene (docs/task.md section 2)
STANDOFFS = (0.005, 0.015, 0.025)


def _resting_object(rng: np.random.Generator, e1: float, e2: float) -> Superquadric:
    """A superquadric standing on the table (local z up) at a random yaw in front of the robot."""
    sizes = rng.uniform([0.02, 0.02, 0.03], [0.05, 0.05, 0.1])
    yaw = Rotation.from_euler("z", rng.uniform(0, 2 * np.pi)).as_matrix()
    center = [rng.uniform(-0.4, -0.3), rng.uniform(-0.1, 0.1), TABLE + sizes[2]]
    return Superquadric(sizes, e1, e2, center, yaw)


def _hand_points(grasp: GraspPose, finger_axis: str = "+x") -> np.ndarray:
    """The planner's default hand points in the world."""
    f = axis_vector(finger_axis)
    w = np.cross(axis_vector(grasp.approach_axis), f)
    local = np.array([np.zeros(3), 0.06 * f, -0.04 * f, 0.03 * w, -0.03 * w])
    return grasp.position + local @ grasp.rotation.T


def _in_a_cone(direction: np.ndarray, cones=DEFAULT_CONES) -> bool:
    """Whether a unit direction lies inside one of the cones."""
    return any(
        np.degrees(np.arccos(np.clip(direction @ np.asarray(c.axis), -1, 1)))
        <= c.half_angle_deg + 1e-6
        for c in cones
    )


@pytest.mark.parametrize(("e1", "e2"), [(0.1, 0.1), (0.1, 1.0), (1.0, 1.0)])
def test_grasps_face_the_centre_from_just_outside_the_surface(e1: float, e2: float) -> None:
    rng = np.random.default_rng(0)
    for _ in range(5):
        sq = _resting_object(rng, e1, e2)
        grasp = plan_grasp(sq, table_height=TABLE, standoffs=STANDOFFS, rng=rng)
        assert grasp is not None
        rot = grasp.rotation
        np.testing.assert_allclose(rot.T @ rot, np.eye(3), atol=1e-9)
        assert np.linalg.det(rot) == pytest.approx(1.0)
        # the centre lies on the hand's +z axis (the reward's alignment term is zero)
        centre_in_hand = rot.T @ (sq.center - grasp.position)
        np.testing.assert_allclose(centre_in_hand[:2], 0.0, atol=1e-9)
        assert centre_in_hand[2] > 0.0
        # the palm is one of the standoffs before the surface, along the approach axis
        gap = np.linalg.norm(sq.center - grasp.position) - sq.radial_distance(-grasp.approach)[0]
        assert min(abs(gap - s) for s in STANDOFFS) < 1e-9
        assert _in_a_cone(grasp.approach)
        points = _hand_points(grasp)
        assert np.all(points[:, 2] >= TABLE + 0.01)
        assert np.all(sq.inside_outside(points) >= 1.0)


def test_a_box_is_approached_face_on_with_the_fingers_across_its_narrow_side() -> None:
    # a sugar-box-like object standing upright, axes aligned with the world
    sq = Superquadric([0.024, 0.0465, 0.088], 0.1, 0.1, [-0.35, 0.0, TABLE + 0.088], np.eye(3))
    grasp = plan_grasp(sq, table_height=TABLE)
    np.testing.assert_allclose(grasp.approach, [0.0, -1.0, 0.0], atol=1e-9)  # side cone, face on
    fingers = grasp.rotation[:, 0]
    np.testing.assert_allclose(np.abs(fingers), [1.0, 0.0, 0.0], atol=1e-9)  # across the 4.8 cm


def test_hand_frame_convention_is_a_parameter() -> None:
    sq = _resting_object(np.random.default_rng(1), 0.1, 1.0)
    grasp = plan_grasp(sq, table_height=TABLE, approach_axis="-x", finger_axis="+y")
    np.testing.assert_allclose(grasp.rotation @ [-1.0, 0.0, 0.0], grasp.approach, atol=1e-12)
    centre_in_hand = grasp.rotation.T @ (sq.center - grasp.position)
    np.testing.assert_allclose(centre_in_hand[1:], 0.0, atol=1e-9)
    assert centre_in_hand[0] < 0.0
    assert np.all(_hand_points(grasp, "+y")[:, 2] >= TABLE + 0.01)


def test_pregrasp_backs_off_along_the_approach_axis() -> None:
    sq = _resting_object(np.random.default_rng(2), 1.0, 1.0)
    grasp = plan_grasp(sq, table_height=TABLE)
    pre = pregrasp_pose(grasp, 0.1)
    np.testing.assert_allclose(grasp.position - pre.position, 0.1 * grasp.approach, atol=1e-12)
    np.testing.assert_array_equal(pre.rotation, grasp.rotation)
    centre_in_hand = pre.rotation.T @ (sq.center - pre.position)
    np.testing.assert_allclose(centre_in_hand[:2], 0.0, atol=1e-9)


def test_no_grasp_for_an_object_below_the_table() -> None:
    sq = Superquadric([0.03, 0.03, 0.05], 0.1, 1.0, [-0.35, 0.0, TABLE - 0.2], np.eye(3))
    assert plan_grasp(sq, table_height=TABLE) is None


def test_no_grasp_when_the_only_cone_comes_from_under_the_table() -> None:
    sq = _resting_object(np.random.default_rng(3), 0.1, 0.1)
    below = (ApproachCone(axis=(0.0, 0.0, 1.0), half_angle_deg=20.0),)
    assert plan_grasp(sq, table_height=TABLE, cones=below) is None


def test_same_rng_seed_gives_the_same_grasp() -> None:
    sq = _resting_object(np.random.default_rng(4), 0.3, 0.6)
    a = plan_grasp(sq, table_height=TABLE, rng=np.random.default_rng(9))
    b = plan_grasp(sq, table_height=TABLE, rng=np.random.default_rng(9))
    np.testing.assert_array_equal(a.position, b.position)
    np.testing.assert_array_equal(a.rotation, b.rotation)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"approach_axis": "+z", "finger_axis": "-z"}, "different axes"),
        ({"approach_axis": "w"}, "axis must be one of"),
        ({"cones": ()}, "cones is empty"),
        ({"standoffs": (-0.01,)}, "standoffs must be non-negative"),
    ],
)
def test_bad_arguments_are_rejected(kwargs: dict, message: str) -> None:
    sq = _resting_object(np.random.default_rng(5), 1.0, 1.0)
    with pytest.raises(ValueError, match=message):
        plan_grasp(sq, table_height=TABLE, **kwargs)


def test_the_score_weights_steer_the_choice() -> None:
    # a box turned 45 deg: face-on approaches lie on the side cone's rim, its axis hits an edge
    yaw = Rotation.from_euler("z", 45, degrees=True).as_matrix()
    sq = Superquadric([0.03, 0.03, 0.08], 0.1, 0.1, [-0.35, 0.0, TABLE + 0.08], yaw)
    only_cone = GraspScoreWeights(
        normal=0.0, width=0.0, cone=1.0, finger=0.0, standoff=0.0, height=0.0
    )
    only_normal = GraspScoreWeights(
        normal=1.0, width=0.0, cone=0.0, finger=0.0, standoff=0.0, height=0.0
    )
    along_axis = plan_grasp(sq, table_height=TABLE, weights=only_cone)
    face_on = plan_grasp(sq, table_height=TABLE, weights=only_normal)
    np.testing.assert_allclose(along_axis.approach, [0.0, -1.0, 0.0], atol=1e-9)
    inward_normal = -sq.normals(face_on.position[None, :] + 0.03 * face_on.approach)[0]
    assert face_on.approach @ inward_normal > 0.999
    assert along_axis.score == pytest.approx(0.0, abs=1e-9)


def test_the_height_weight_turns_a_tall_object_s_grasp_from_its_top_to_its_side() -> None:
    # a tall box turned 20 deg: its top faces the top-down cone's axis square, its sides do not
    yaw = Rotation.from_euler("z", 20, degrees=True).as_matrix()
    sq = Superquadric([0.03, 0.03, 0.09], 0.1, 0.1, [-0.35, 0.0, TABLE + 0.09], yaw)
    cones = (
        ApproachCone(axis=(0.0, 0.0, -1.0), half_angle_deg=30.0),
        ApproachCone(axis=(0.0, -1.0, 0.0), half_angle_deg=30.0),
    )
    no_height = GraspScoreWeights(height=0.0)
    by_the_top = plan_grasp(sq, table_height=TABLE, cones=cones, weights=no_height)
    assert by_the_top.approach[2] < -0.9
    by_the_side = plan_grasp(sq, table_height=TABLE, cones=cones)  # default height weight
    assert abs(by_the_side.approach[2]) < 0.1
