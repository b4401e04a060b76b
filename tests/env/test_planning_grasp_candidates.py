"""Ranked grasp candidates: best first, the first is plan_grasp's, orientations kept apart."""

from __future__ import annotations

import numpy as np
import pytest
from icub_grasp_env.planning import Superquadric, plan_grasp
from icub_grasp_env.planning.grasp import plan_grasps
from scipy.spatial.transform import Rotation

TABLE = 0.95


def _can() -> Superquadric:
    """A soup-can-like cylinder standing on the table, turned 30 deg."""
    yaw = Rotation.from_euler("z", 30, degrees=True).as_matrix()
    return Superquadric([0.034, 0.034, 0.051], 0.1, 1.0, [-0.35, 0.1, TABLE + 0.051], yaw)


def _angle_deg(a: np.ndarray, b: np.ndarray) -> float:
    """Angle of the rotation between two rotation matrices."""
    return float(np.degrees(np.arccos(np.clip((np.trace(a.T @ b) - 1.0) / 2.0, -1.0, 1.0))))


def test_candidates_are_ranked_and_the_first_is_plan_grasps_pose() -> None:
    grasps = plan_grasps(
        _can(), table_height=TABLE, rng=np.random.default_rng(3), max_candidates=10
    )
    best = plan_grasp(_can(), table_height=TABLE, rng=np.random.default_rng(3))
    assert len(grasps) == 10
    np.testing.assert_array_equal(grasps[0].position, best.position)
    np.testing.assert_array_equal(grasps[0].rotation, best.rotation)
    scores = [g.score for g in grasps]
    assert scores == sorted(scores, reverse=True)


@pytest.mark.parametrize("separation", [10.0, 30.0])
def test_candidate_orientations_are_at_least_the_separation_apart(separation: float) -> None:
    grasps = plan_grasps(
        _can(),
        table_height=TABLE,
        rng=np.random.default_rng(4),
        max_candidates=12,
        min_separation_deg=separation,
    )
    assert len(grasps) >= 4
    angles = [
        _angle_deg(a.rotation, b.rotation) for i, a in enumerate(grasps) for b in grasps[i + 1 :]
    ]
    assert min(angles) >= separation


def test_no_feasible_pose_gives_no_candidates() -> None:
    sunk = Superquadric([0.03, 0.03, 0.05], 0.1, 1.0, [-0.35, 0.0, TABLE - 0.2], np.eye(3))
    assert plan_grasps(sunk, table_height=TABLE, max_candidates=5) == []


def test_max_candidates_must_be_positive() -> None:
    with pytest.raises(ValueError, match="max_candidates must be at least 1, got 0"):
        plan_grasps(_can(), table_height=TABLE, max_candidates=0)
