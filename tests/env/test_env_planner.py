"""The env's superquadric planner adapter: the grasp puts the object centre at the hand offset."""

from __future__ import annotations

import numpy as np
from icub_grasp_env.envs.grasp_planners import GRASP_OFFSET, GraspPlanner, SuperquadricPlanner
from icub_grasp_env.planning import Superquadric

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
