"""The env's superquadric planner adapter: the grasp puts the object centre at the hand offset."""

from __future__ import annotations

import numpy as np
import pytest
from icub_grasp_env.envs.grasp_planners import GRASP_OFFSET, GraspPlanner, SuperquadricPlanner
from icub_grasp_env.envs.reward import approach_axis_distance
from icub_grasp_env.planning import Superquadric, pregrasp_pose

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
