"""The env's superquadric planner adapter: the grasp puts the object centre at the hand offset."""

from __future__ import annotations

import numpy as np
import pytest
from icub_grasp_env.envs.grasp_planners import (
    GRASP_OFFSET,
    GraspPlanner,
    SuperquadricPlanner,
    palm_advance,
)
from icub_grasp_env.envs.reward import approach_axis_distance
from icub_grasp_env.planning import GraspPose, Superquadric, pregrasp_pose

TABLE = 0.95


def test_grasp_holds_the_centre_at_the_offset_and_faces_the_object():
    can = Superquadric(
        np.array([0.034, 0.034, 0.051]), 0.1, 1.0, np.array([-0.3, 0.15, 1.001]), np.eye(3)
    )
    points = can.sample_surface(400, np.random.default_rng(0))
    planner = SuperquadricPlanner()
    assert isinstance(planner, GraspPlanner)
    grasp, centre = planner.plan(points, TABLE, np.random.default_rng(1))
    np.testing.assert_allclose(centre, can.center, atol=0.005)
    local = grasp.rotation.T @ (centre - grasp.position)
    np.testing.assert_allclose(local[:2], GRASP_OFFSET[:2], atol=1e-9)
    assert 0.03 < local[2] < 0.08  # in front of the palm: radius + standoff
    assert grasp.approach @ [0.0, -1.0, 0.0] > 0.7 or grasp.approach[2] < -0.5  # side or top


def test_the_alignment_reward_sees_no_distance_at_the_planned_grasp():
    can = Superquadric(
        np.array([0.034, 0.034, 0.051]), 0.1, 1.0, np.array([-0.3, 0.15, 1.001]), np.eye(3)
    )
    points = can.sample_surface(400, np.random.default_rng(0))
    grasps, centre = SuperquadricPlanner().plan_candidates(points, TABLE, np.random.default_rng(1))
    for grasp in grasps:
        np.testing.assert_allclose(grasp.axis_point, GRASP_OFFSET)
        at_grasp = approach_axis_distance(centre, grasp.position, grasp.rotation, grasp.axis_point)
        assert at_grasp == pytest.approx(0.0, abs=1e-9)
        before = pregrasp_pose(grasp, 0.05)  # the policy's start: on the same line
        assert approach_axis_distance(
            centre, before.position, before.rotation, before.axis_point
        ) == pytest.approx(0.0, abs=1e-9)


def _wall(depth: float, y: float = 0.0) -> np.ndarray:
    """Cloud points on a 4 x 4 cm square in the plane z = depth, around (0, y)."""
    g = np.linspace(-0.02, 0.02, 9)
    x, yy = np.meshgrid(g, y + g)
    return np.column_stack([x.ravel(), yy.ravel(), np.full(x.size, depth)])


def test_the_palm_advances_to_the_observed_surface_on_its_approach_line():
    palm = GraspPose(np.zeros(3), np.eye(3), 0.0)  # approach +z from the origin
    assert palm_advance(palm, _wall(0.045), 0.005, 0.06, 0.02) == pytest.approx(0.04)
    assert palm_advance(palm, _wall(0.2), 0.005, 0.06, 0.02) == pytest.approx(0.06)  # capped
    assert palm_advance(palm, _wall(0.003), 0.005, 0.06, 0.02) == 0.0  # already that close
    assert palm_advance(palm, _wall(0.045, y=0.1), 0.005, 0.06, 0.02) == 0.0  # off the line
    assert palm_advance(palm, _wall(-0.03), 0.005, 0.06, 0.02) == 0.0  # behind the palm
    assert palm_advance(palm, _wall(0.045), 0.005, 0.0, 0.02) == 0.0  # advance turned off


def test_the_palm_moves_on_only_along_its_approach_and_not_on_a_well_fitted_can():
    can = Superquadric(
        np.array([0.034, 0.034, 0.051]), 0.1, 1.0, np.array([-0.3, 0.15, 1.001]), np.eye(3)
    )
    points = can.sample_surface(2000, np.random.default_rng(0))
    moved, _ = SuperquadricPlanner().plan_candidates(points, TABLE, np.random.default_rng(1))
    kept, _ = SuperquadricPlanner(max_advance=0.0).plan_candidates(
        points, TABLE, np.random.default_rng(1)
    )
    for a, b in zip(moved, kept, strict=True):
        np.testing.assert_array_equal(a.rotation, b.rotation)
        step = (a.position - b.position) @ a.approach
        np.testing.assert_allclose(a.position - b.position, step * a.approach, atol=1e-12)
        assert 0.0 <= step < 0.005  # the superquadric's surface is the cloud's: the palm stays
