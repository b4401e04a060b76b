"""The reset's grasp fallbacks: the next candidate when the arm cannot reach one, the rate at
which one placement gives an episode start, and the flat objects standing in the camera's view."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from icub_grasp_env.envs import ICubGraspEnv
from icub_grasp_env.envs.camera import HeadCamera
from icub_grasp_env.envs.grasp_planners import SuperquadricPlanner
from icub_grasp_env.errors import PlanningError
from icub_grasp_env.objects import resolve
from icub_grasp_env.planning import GraspPose
from icub_grasp_env.robot.spec_tables import TABLE_TOP_Z

OBJ = "tomato_soup_can"
OUT_OF_REACH = np.array([0.0, 0.0, 1.5])  # m above a planned grasp: beyond the arm


def _lifted(grasp: GraspPose) -> GraspPose:
    """The same hand orientation 1.5 m higher, where no arm posture puts the hand."""
    return GraspPose(grasp.position + OUT_OF_REACH, grasp.rotation, grasp.score)


class _UnreachableFirst:
    """The superquadric planner's candidates behind `n_unreachable` poses out of reach."""

    def __init__(self, n_unreachable: int, keep_reachable: bool = True):
        self._inner = SuperquadricPlanner()
        self.n_unreachable, self.keep_reachable = n_unreachable, keep_reachable

    def plan(self, points, table_height, rng):
        planned = self.plan_candidates(points, table_height, rng)
        return planned[0][0], planned[1]

    def plan_candidates(self, points, table_height, rng):
        grasps, centre = self._inner.plan_candidates(points, table_height, rng)
        far = [_lifted(g) for g in grasps[: self.n_unreachable]]
        return far + (grasps if self.keep_reachable else []), centre


def test_an_unreachable_best_grasp_falls_back_to_the_next_candidate():
    plain = ICubGraspEnv(obj=OBJ, max_reset_attempts=1)
    fallback = ICubGraspEnv(obj=OBJ, grasp_planner=_UnreachableFirst(2), max_reset_attempts=1)
    for seed in (0, 1):
        obs_plain, _ = plain.reset(seed=seed)
        obs_fallback, _ = fallback.reset(seed=seed)
        # same placement and plan: the start is the plain env's, bit for bit
        np.testing.assert_array_equal(fallback.grasp_pose.position, plain.grasp_pose.position)
        for key in obs_plain:
            np.testing.assert_array_equal(obs_fallback[key], obs_plain[key])
    plain.close()
    fallback.close()


def test_only_unreachable_grasps_raise_the_planning_error_with_the_reason():
    planner = _UnreachableFirst(3, keep_reachable=False)
    env = ICubGraspEnv(obj=OBJ, grasp_planner=planner, max_reset_attempts=2)
    with pytest.raises(
        PlanningError,
        match=rf"'{OBJ}' after 2 placements \(no IK solution 10 cm before the grasp\)",
    ):
        env.reset(seed=0)
    env.close()


SINGLE_PLACEMENT_RATE = {"mustard_bottle": (20, 0.95), "power_drill": (40, 0.75)}
"""Seeds and the share of them that one placement must start. The drill's best grasps are the
hardest for the arm: one placement started 69 of seeds 0-79 before the grasp-physics changes
(their gaze turns the planner's view onto the object, their eyes look 30 degrees lower) and 32
of seeds 0-39 after, lying; 40 of 40 standing on its battery base (the env tries up to 10
placements by default)."""


@pytest.mark.parametrize("obj", sorted(SINGLE_PLACEMENT_RATE))
def test_one_placement_gives_an_episode_start_for_most_seeds(obj):
    # two of the objects whose best grasp the arm often cannot reach (about half the seeds)
    seeds, rate = SINGLE_PLACEMENT_RATE[obj]
    env = ICubGraspEnv(obj=obj, max_reset_attempts=1)
    failures = []
    for seed in range(seeds):
        try:
            env.reset(seed=seed)
        except PlanningError as error:
            failures.append((seed, str(error)))
    env.close()
    print(f"{obj}: {seeds - len(failures)}/{seeds} single-placement resets succeed")
    assert seeds - len(failures) >= rate * seeds, failures


@pytest.mark.parametrize("obj", ["pudding_box", "power_drill"])
def test_a_flat_object_starts_standing_in_the_head_cameras_view(obj):
    # its graspable configuration (the first resting pose) survives the settling and the arm's
    # move to the pregrasp pose, and the head camera sees it
    env = ICubGraspEnv(obj=obj)
    asset, ids = resolve(obj), env.scene.ids
    up = np.zeros(9)
    mujoco.mju_quat2Mat(up, asset.resting_poses[0])
    camera = HeadCamera(env.model, ids.head_camera, None)
    geoms = np.flatnonzero(env.model.geom_bodyid == ids.object_body)
    for seed in range(3):
        env.reset(seed=seed)
        height = env.data.xipos[ids.object_body][2] - TABLE_TOP_Z
        assert height == pytest.approx(asset.resting_heights[0], abs=0.003)
        # the object-frame axis that stood vertical in the resting pose still does
        standing = env.data.xmat[ids.object_body].reshape(3, 3) @ up.reshape(3, 3)[2]
        assert standing[2] > np.cos(np.deg2rad(3.0))
        assert len(camera.object_points(env.data, geoms)) > 200
    camera.close()
    env.close()
