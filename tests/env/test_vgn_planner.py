"""The env with grasp_planner="vgn": weights from the argument or the environment, one-line
errors without them, the centre of the segmented cloud, a reachable grasp per reset, poses
ranked low on the object and from the hand's side first, jaws centred along their plates and
top grasps offered rolled, and virtual views that see the object
where it is."""

from __future__ import annotations

import gymnasium as gym
import icub_grasp_env  # noqa: F401  (registers ICubGrasp-v0)
import numpy as np
import pytest
from icub_grasp_env.envs import ICubGraspEnv
from icub_grasp_env.envs.camera import HeadCamera
from icub_grasp_env.envs.grasp_planners import GRASP_OFFSET
from icub_grasp_env.envs.reward import approach_axis_distance
from icub_grasp_env.envs.vgn_planner import (
    ACROSS_Y,
    AROUND,
    HEIGHT_ALLOWANCE,
    MAX_SHIFT,
    ROLL_DEG,
    VIEW_DISTANCE,
    VIEW_ELEVATION,
    WEIGHTS_ENV,
    VGNPlanner,
    centred,
    with_rolls,
)
from icub_grasp_env.envs.views import SceneViews
from icub_grasp_env.errors import InvalidArgumentError, PlanningError, WeightsFileError
from icub_grasp_env.objects.proxies import PROXY_NAMES
from icub_grasp_env.planning import GraspPose, pregrasp_pose
from icub_grasp_env.planning.jaw_to_hand import LINE_RADIUS
from icub_grasp_env.planning.vgn_detect import JawGrasp

RESETS = 20
REACHABLE_SHARE = 0.9


def test_without_weights_the_env_says_where_to_get_them(monkeypatch):
    monkeypatch.delenv(WEIGHTS_ENV, raising=False)
    with pytest.raises(WeightsFileError) as error:
        gym.make("ICubGrasp-v0", obj="sugar_box", grasp_planner="vgn")
    message = str(error.value)
    assert "\n" not in message
    assert "ethz-asl/vgn" in message and "vgn_weights" in message and WEIGHTS_ENV in message


def test_weights_without_vgn_are_refused(tmp_path):
    with pytest.raises(InvalidArgumentError, match="only read with grasp_planner='vgn'"):
        ICubGraspEnv(obj="sugar_box", vgn_weights=tmp_path / "vgn_conv.pth")


def test_the_environment_variable_gives_the_weights(monkeypatch, vgn_weights):
    monkeypatch.setenv(WEIGHTS_ENV, str(vgn_weights))
    env = gym.make("ICubGrasp-v0", obj="tomato_soup_can", grasp_planner="vgn")
    assert isinstance(env.unwrapped.planner, VGNPlanner)
    env.close()


def test_the_centre_is_the_segmented_clouds_and_the_grasp_faces_it(vgn_weights):
    env = ICubGraspEnv(obj="mustard_bottle", grasp_planner="vgn", vgn_weights=vgn_weights)
    seen = {}
    plan = env.planner.plan_views

    def spy(views, points, table_height, rng):
        seen["points"] = points
        return plan(views, points, table_height, rng)

    env.planner.plan_views = spy
    for seed in (0, 1):
        obs, _ = env.reset(seed=seed)
        centre, grasp = obs["superquadric_center"], env.grasp_pose
        np.testing.assert_allclose(centre, np.median(seen["points"], axis=0))
        local = grasp.rotation.T @ (centre - grasp.position)
        assert local[2] > 0.0  # in front of the palm
        for pose in (grasp, pregrasp_pose(grasp, 0.05)):  # the alignment reward's 0
            distance = approach_axis_distance(centre, pose.position, pose.rotation, pose.axis_point)
            assert distance == pytest.approx(0.0, abs=1e-9)
        true_centre = env.data.xipos[env.scene.ids.object_body]
        assert np.linalg.norm(centre - true_centre) < 0.08  # the visible side's median
    env.close()


def _surface_height(pose: GraspPose, points: np.ndarray) -> float:
    """Height of the first cloud point on the pose's centre line (through GRASP_OFFSET)."""
    start = pose.position + pose.rotation @ np.asarray(GRASP_OFFSET)
    rel = points - start
    along = rel @ pose.approach
    across_sq = np.einsum("ij,ij->i", rel, rel) - along**2
    near = along[(across_sq < LINE_RADIUS**2) & (along > -0.03)]
    return float((start + near.min() * pose.approach)[2])


def test_the_bottle_is_offered_low_and_from_the_hands_side_first(vgn_weights):
    env = ICubGraspEnv(obj="mustard_bottle", grasp_planner="vgn", vgn_weights=vgn_weights)
    plans = []
    plan = env.planner.plan_views

    def spy(views, points, table_height, rng):
        planned = plan(views, points, table_height, rng)
        plans.append((points, planned))
        return planned

    env.planner.plan_views = spy
    for seed in (0, 1, 2):
        env.reset(seed=seed)
    env.close()
    for points, (poses, centre) in (p for p in plans if p[1] is not None):
        across = [pose.approach[1] > ACROSS_Y for pose in poses]
        assert across == sorted(across)  # reaching over to the far side: last
        heights = [_surface_height(pose, points) for pose in poses if pose.approach[1] <= ACROSS_Y]
        excess = np.maximum(np.array(heights) - centre[2] - HEIGHT_ALLOWANCE, 0.0)
        assert np.all(np.diff(excess) > -0.005)  # the bottle's neck and cap after its body


@pytest.mark.slow
@pytest.mark.parametrize("obj", PROXY_NAMES)  # the pudding box standing (lying: 0 of 20)
def test_vgn_gives_a_reachable_grasp_in_most_single_placements(obj, vgn_weights):
    env = ICubGraspEnv(obj=obj, grasp_planner="vgn", vgn_weights=vgn_weights, max_reset_attempts=1)
    started = 0
    for seed in range(RESETS):
        try:
            obs, _ = env.reset(seed=seed)
        except PlanningError:
            continue
        started += 1
        assert all(np.all(np.isfinite(value)) for value in obs.values())
        np.testing.assert_allclose(
            env.grasp_pose.rotation.T @ env.grasp_pose.rotation, np.eye(3), atol=1e-9
        )
    env.close()
    assert started >= REACHABLE_SHARE * RESETS, f"{started} of {RESETS} resets started"


def test_virtual_views_see_the_object_where_it_is():
    env = ICubGraspEnv(obj="sugar_box")
    env.reset(seed=3)
    ids = env.scene.ids
    camera = HeadCamera(env.model, ids.head_camera, None)
    geoms = np.flatnonzero(env.model.geom_bodyid == ids.object_body)
    views = SceneViews(camera, env.model, env.data, geoms, ids.table_geom)
    body_pos = env.data.xpos[ids.object_body]
    body_rot = env.data.xmat[ids.object_body].reshape(3, 3)
    half = 0.5 * np.array([0.093, 0.048, 0.176])  # the proxy's size (rounded edges, 3 mm)
    for azimuth in AROUND:
        points = views.virtual(body_pos, VIEW_DISTANCE, azimuth, VIEW_ELEVATION).object_points()
        local = np.abs((points - body_pos) @ body_rot)
        assert len(points) > 500
        assert np.all(local <= half + 0.002)  # inside the box's bounds
        assert np.all(np.max(local - half, axis=1) > -0.004)  # and on one of its faces
    camera.close()
    env.close()


def _jaw(approach, jaw_axis, position=(-0.35, 0.1, 1.1)) -> JawGrasp:
    """A jaw grasp of the given approach and closing axis (unit, orthogonal), quality 0.9."""
    approach, jaw_axis = np.asarray(approach, float), np.asarray(jaw_axis, float)
    rotation = np.stack([np.cross(jaw_axis, approach), jaw_axis, approach], axis=1)
    return JawGrasp(np.asarray(position, float), rotation, 0.08, 0.9)


def test_a_jaw_moves_along_its_plates_onto_the_centre_by_at_most_the_limit():
    top = _jaw((0.0, 0.0, -1.0), (1.0, 0.0, 0.0))  # plates along world y
    centre = top.position + np.array([0.01, 0.02, -0.05])
    moved = centred([top], centre)[0]
    np.testing.assert_allclose(moved.position - top.position, [0.0, 0.02, 0.0], atol=1e-12)
    np.testing.assert_array_equal(moved.rotation, top.rotation)
    far = centred([top], top.position + np.array([0.0, -0.1, 0.0]))[0]
    np.testing.assert_allclose(far.position - top.position, [0.0, -MAX_SHIFT, 0.0], atol=1e-12)


def test_top_grasps_come_rolled_first_and_never_reaching_across():
    top = _jaw((0.0, 0.0, -1.0), (1.0, 0.0, 0.0))
    side = _jaw((0.0, -1.0, 0.0), (1.0, 0.0, 0.0))
    jaws = with_rolls([top, side])
    assert jaws[-2] is top and jaws[-1] is side  # the side grasp alone, after the top's turns
    turns = jaws[:-2]
    assert len(turns) == 1  # of +-ROLL_DEG, the one approaching along +y reaches across
    assert turns[0].approach[1] <= ACROSS_Y
    assert float(-turns[0].approach[2]) == pytest.approx(np.cos(np.deg2rad(ROLL_DEG)))
    np.testing.assert_allclose(turns[0].jaw_axis, top.jaw_axis, atol=1e-12)


def test_the_turn_nearer_the_approach_cones_comes_first():
    top = _jaw((0.0, 0.0, -1.0), (0.0, 1.0, 0.0))  # turns towards -x and +x, neither across
    first, second, original = with_rolls([top])
    assert original is top
    assert first.approach[0] < 0.0 < second.approach[0]  # away from the robot, over its near edge


def test_a_grasp_beyond_the_top_cone_is_not_turned():
    tilted = _jaw((-np.sqrt(0.5), 0.0, -np.sqrt(0.5)), (0.0, 1.0, 0.0))  # 45 degrees off vertical
    assert with_rolls([tilted]) == [tilted]
