"""The head camera's gaze: at reset the neck turns the camera to the planner's object centre
estimate, and each step re-aims it while the arm's IK moves the torso (and the head with it).

Gaze error, as used here: the object's true centre (its body position) in the head camera's
frame at fresh kinematics (mj_kinematics + mj_camlight on a copy of the state), as
(|x / depth| / tan(fovx / 2), |y / depth| / tan(fovy / 2)) for the 640 x 480 planning image:
fractions of the image half-width and half-height, 0 at the image centre, 1 at its edge.

The neck pitches 40 degrees down and 22 up and turns 50 degrees sideways; the eyes look 30
degrees below the head's forward axis. A start can still put the object beyond the neck's reach
(the torso leaning far over it): such seeds are told apart by the neck angles that would centre
the object, solved with the limits lifted. The outcome tests assert the gaze where they are within
the limits, and that all but one of the 20 seeds are.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from icub_grasp_env.envs import ICubGraspEnv
from icub_grasp_env.envs.gaze import look_at

SEEDS = range(300, 320)  # used by no other test
OBJECTS = ("mustard_bottle", "sugar_box")
STEPS = 100
AMPLITUDE = 0.5  # random cartesian actions in [-0.5, 0.5]: up to 1 mm and 5 mrad per step
TOLERANCE = 0.15  # gaze error, fractions of the image half-width / half-height
MIN_COVERAGE = 0.01  # of the head camera's pixels showing the object at reset
HEIGHT, WIDTH = 480, 640  # the planner's images
UNLIMITED = np.array([[-2.5, 1.5], [-2.5, 2.5]])  # rad: neck pitch, yaw with the limits lifted


class _Gaze:
    """Gaze error, object coverage and the neck's reach for one env's current scene."""

    def __init__(self, env: ICubGraspEnv):
        self.env, model, ids = env, env.model, env.scene.ids
        self.scratch = mujoco.MjData(model)
        self.camera = ids.head_camera
        self.tan_y = np.tan(np.radians(model.cam_fovy[self.camera]) / 2)
        self.tan_x = self.tan_y * WIDTH / HEIGHT
        self.object_geoms = np.flatnonzero(model.geom_bodyid == ids.object_body)
        self.renderer = mujoco.Renderer(model, HEIGHT, WIDTH)

    def _fresh(self) -> mujoco.MjData:
        """A copy of the env's state with its kinematics and camera poses computed."""
        self.scratch.qpos[:] = self.env.data.qpos
        mujoco.mj_kinematics(self.env.model, self.scratch)
        mujoco.mj_camlight(self.env.model, self.scratch)
        return self.scratch

    def error(self) -> float:
        """The larger of the object centre's two image coordinates (inf: behind the camera)."""
        data, ids = self._fresh(), self.env.scene.ids
        centre = self.env.data.qpos[ids.object_qpos][:3]
        local = data.cam_xmat[self.camera].reshape(3, 3).T @ (centre - data.cam_xpos[self.camera])
        depth = -local[2]  # MuJoCo cameras look along -z
        if depth <= 0:
            return np.inf
        return max(abs(local[0] / depth) / self.tan_x, abs(local[1] / depth) / self.tan_y)

    def reachable(self) -> bool:
        """Whether the neck angles centring the object's estimated centre are within its limits."""
        data, ids = self._fresh(), self.env.scene.ids
        target = self.env.episode_start.center
        q = look_at(self.env.model, data, self.camera, ids.gaze_qpos, UNLIMITED, target)
        return bool(np.all((q >= ids.gaze_range[:, 0]) & (q <= ids.gaze_range[:, 1])))

    def coverage(self) -> float:
        """The fraction of the head camera's 640 x 480 pixels showing the object."""
        self.renderer.update_scene(self.env.data, camera=self.camera)
        self.renderer.enable_segmentation_rendering()
        segmentation = self.renderer.render()
        self.renderer.disable_segmentation_rendering()
        ids, types = segmentation[..., 0], segmentation[..., 1]
        shown = (types == mujoco.mjtObj.mjOBJ_GEOM) & np.isin(ids, self.object_geoms)
        return float(shown.mean())

    def close(self) -> None:
        self.renderer.close()


def _episode(env: ICubGraspEnv, gaze: _Gaze, seed: int) -> dict:
    """Reset, then up to STEPS random arm actions (fingers still); the gaze at both ends."""
    env.reset(seed=seed)
    record = {
        "seed": seed,
        "reset_error": gaze.error(),
        "reset_reachable": gaze.reachable(),
        "coverage": gaze.coverage(),
    }
    rng = np.random.default_rng(seed)
    action = np.zeros(15, dtype=np.float32)
    for steps in range(1, STEPS + 1):  # noqa: B007 (the steps taken are recorded)
        action[:6] = rng.uniform(-AMPLITUDE, AMPLITUDE, 6)
        _, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            break
    # an episode ended early (by the hand pushing the object, say) is judged at its last step
    record.update(
        steps=steps,
        end=info["termination"],
        moved_error=gaze.error(),
        moved_reachable=gaze.reachable(),
    )
    return record


@pytest.fixture(scope="module", params=OBJECTS)
def episodes(request) -> list[dict]:
    env = ICubGraspEnv(obj=request.param, max_reset_attempts=3)
    gaze = _Gaze(env)
    records = [_episode(env, gaze, seed) for seed in SEEDS]
    gaze.close()
    env.close()
    reset = [r["reset_error"] for r in records if r["reset_reachable"]]
    moved = [r["moved_error"] for r in records if r["moved_reachable"]]
    print(
        f"\n{request.param}: the neck reaches the object on {len(reset)}/{len(SEEDS)} seeds at "
        f"reset (largest gaze error {max(reset, default=0):.3f}), {len(moved)} after the arm "
        f"moved ({max(moved, default=0):.3f})"
    )
    return records


def test_look_at_centres_a_target_from_stale_camera_poses():
    env = ICubGraspEnv(obj="mustard_bottle")
    model, ids = env.model, env.scene.ids
    data = mujoco.MjData(model)
    data.qpos[:] = env.scene.initial_qpos  # cam_xpos / cam_xmat still zero: nothing computed
    target = np.array([-0.40, 0.10, 1.00])  # on the table, left of the initial gaze
    q = look_at(model, data, ids.head_camera, ids.gaze_qpos, ids.gaze_range, target)
    gaze = _Gaze(env)
    env.data.qpos[:] = data.qpos
    env.data.qpos[ids.object_qpos.start : ids.object_qpos.start + 3] = target
    assert gaze.error() < 1e-3, q
    gaze.close()
    env.close()


def test_reset_centres_the_object_where_the_neck_reaches_it(episodes):
    reached = [r for r in episodes if r["reset_reachable"]]
    assert len(reached) >= 5  # the assertion below is not vacuous
    assert [r for r in reached if r["reset_error"] > TOLERANCE] == []


def test_the_gaze_follows_the_object_while_the_arm_moves(episodes):
    reached = [r for r in episodes if r["moved_reachable"]]
    assert len(reached) >= 5
    assert [r for r in reached if r["moved_error"] > TOLERANCE] == []


def test_the_object_covers_one_percent_of_the_image_where_the_neck_reaches_it(episodes):
    reached = [r for r in episodes if r["reset_reachable"]]
    assert [r for r in reached if r["coverage"] < MIN_COVERAGE] == []


def test_the_neck_reaches_the_object_on_all_but_one_seed(episodes):
    # with the eyes tilted 30 degrees down the neck's range covers the object on all but the
    # rare start where the torso leans far forward (mustard seed 309: 41 degrees, the neck
    # would have to pitch up 32 degrees, its limit is 22)
    reached = [r for r in episodes if r["reset_reachable"] and r["moved_reachable"]]
    assert len(reached) >= len(SEEDS) - 1


def test_the_re_aim_moves_only_the_neck():
    # the neck's servo targets are all it writes; the head's motion reaches the arm only through
    # the torso's dynamics, which the (force-bounded) torso servos hold to 0.1 mm at the hand
    tracked = ICubGraspEnv(obj="mustard_bottle")
    still = ICubGraspEnv(obj="mustard_bottle")
    still._gaze.track = lambda: None
    neck = tracked.scene.ids.gaze_actuators
    for env in (tracked, still):
        env.reset(seed=SEEDS[0])
    rng = np.random.default_rng(SEEDS[0])
    action = np.zeros(15, dtype=np.float32)
    turned = 0.0
    for _ in range(STEPS):
        action[:6] = rng.uniform(-AMPLITUDE, AMPLITUDE, 6)
        obs_tracked, _, end_tracked, _, _ = tracked.step(action)
        obs_still, _, end_still, _, _ = still.step(action)
        assert end_tracked == end_still
        others = np.ones(tracked.model.nu, dtype=bool)
        others[neck] = False
        np.testing.assert_allclose(tracked.data.ctrl[others], still.data.ctrl[others], atol=1e-4)
        np.testing.assert_allclose(obs_tracked["cartesian"], obs_still["cartesian"], atol=1e-3)
        turned = max(turned, np.abs(tracked.data.ctrl[neck] - still.data.ctrl[neck]).max())
    assert turned > 0.01  # the head did turn
    tracked.close()
    still.close()
