"""ICubGrasp-v0: grasp and lift an object with the iCub's right hand (the RESPRECT task)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, ClassVar

import gymnasium as gym
import mujoco
import numpy as np

from icub_grasp_env.envs import arguments
from icub_grasp_env.envs.action import ActionMapping, action_space
from icub_grasp_env.envs.camera import HeadCamera
from icub_grasp_env.envs.contacts import FingertipTouch
from icub_grasp_env.envs.gaze import GazeTracker
from icub_grasp_env.envs.grasp_planners import GraspPlanner, ViewGraspPlanner
from icub_grasp_env.envs.observation import (
    OBS_MODES,
    FrameHistory,
    center_in_hand,
    observation_space,
)
from icub_grasp_env.envs.placement import RESTING_POSE_MODES, Placement
from icub_grasp_env.envs.pose import cartesian_pose, matrix_to_ypr, ypr_to_quat
from icub_grasp_env.envs.reset import EpisodeStart, EpisodeStarter
from icub_grasp_env.envs.reward import MAX_RETURN, approach_axis_distance, step_reward
from icub_grasp_env.envs.scene import Scene, compose_scene
from icub_grasp_env.envs.termination import IK_FAILURE_MODES, rule_for, tilt_angle, up_in_body
from icub_grasp_env.envs.viewer import RENDER_SIZE, SceneViewer
from icub_grasp_env.errors import PlanningError
from icub_grasp_env.objects import ObjectAsset, resolve
from icub_grasp_env.planning import GraspPose
from icub_grasp_env.robot.description import ICUB
from icub_grasp_env.robot.spec_tables import OBJECT_AREA, TABLE_HALF_SIZE, TABLE_POS, TABLE_TOP_Z

FRAME_SKIP = 5
ELAPSED_UNIT = 100.0  # env steps per unit of the `elapsed` observation
OBJECT_DRAWS = 3  # objects tried per reset when `obj` holds several (one may have no grasp)
TABLE_X = (TABLE_POS[0] - TABLE_HALF_SIZE[0], TABLE_POS[0] + TABLE_HALF_SIZE[0])
TABLE_Y = (TABLE_POS[1] - TABLE_HALF_SIZE[1], TABLE_POS[1] + TABLE_HALF_SIZE[1])


def _index(ids: np.ndarray) -> slice | np.ndarray:
    """A slice for consecutive ids (cheaper to index with every step), else the ids themselves."""
    ids = np.asarray(ids)
    if len(ids) and np.array_equal(ids, np.arange(ids[0], ids[0] + len(ids))):
        return slice(int(ids[0]), int(ids[0]) + len(ids))
    return ids


class ICubGraspEnv(gym.Env):
    """Grasp an object on a table with the iCub humanoid's 9-motor right hand and lift it 10 cm.

    ## Description

    The RESPRECT task (Ceola et al. 2024) in MuJoCo. Each episode places one object on the table
    in a stable resting pose; a grasp planner (superquadrics by default, or VGN: see "Grasp
    planners") reads the object from the head camera's depth and segmentation and plans a hand
    pose; the hand is moved by IK to 5 cm before that pose. The policy then approaches, closes the
    fingers and lifts.

    ## Action Space

    `Box(-1, 1, (15,), float32)`, scaled to increments (values outside [-1, 1] are clipped):

    | index | range | controls | unit per 1.0 |
    | --- | --- | --- | --- |
    | 0-2 | [-1, 1] | hand target x, y, z (world) | 0.002 m |
    | 3-5 | [-1, 1] | hand target yaw, pitch, roll (z-y'-x'') | 0.01 rad |
    | 6-13 | [-1, 1] | r_hand_finger, r_thumb_oppose, r_thumb_proximal, r_thumb_distal, | 0.2 rad |
    |      |         | r_index_proximal, r_index_distal, r_middle_proximal, r_middle_distal | |
    | 14 | [-1, 1] | r_pinky | 0.4 rad |

    The cartesian increments add to the last *target* pose of the `r_hand_dh_frame`; IK over the
    torso and right arm (one warm-started damped least-squares iteration) sets the arm servos
    each step. Hand motor targets are the current motor positions plus the increments, clipped to
    the control ranges. Each env step runs `frame_skip` = 5 physics steps (25 ms). An action with
    a NaN or infinite entry, or of another shape than (15,), raises `InvalidActionError` (a
    `ValueError`) naming the entry or the shape, and leaves the simulation untouched.

    ## Observation Space

    A Dict: `cartesian` (6: hand position in m + yaw, pitch, roll in rad), `joints` (9: hand motor
    positions, the tendon lengths of the actuators), `touch` (5: 1.0 where the thumb, index, middle,
    ring, little fingertip touches the object), `superquadric_center` (3: the planner's estimate of
    the object centre, fixed for the episode: the superquadric's centre, or with VGN the per-axis
    median of the head camera's segmented object cloud). `obs_mode="pixels"` adds `pixels`, uint8
    (3, H, W, 3): the head-camera RGB frames t, t-1, t-2, most recent first (at reset, three copies
    of the first frame). `privileged=True` adds `object_pose` (7: position + wxyz quaternion).
    `hand_frame=True` adds `center_in_hand` (3: the superquadric centre in the hand frame, m) and
    `hand_rotation` (9: the hand frame's rotation matrix, row-major): nothing that `cartesian` and
    `superquadric_center` do not hold, in the form a network learns from (yaw/pitch/roll and a
    world-frame centre make the approach a rotation the network must learn first).
    `elapsed=True` adds `elapsed` (1: the env steps since the reset, in hundreds), the clock a
    policy needs to tell a pause in its schedule from its end.

    ## Rewards

    +1 (added to the shaping terms) on success. -1 (alone) when the object is moved or falls and on
    the step limit. Otherwise the sum of: the change in the number of fingertips touching the
    object; 1000 x the object's height change this step (gains only with >= 2 fingertips touching,
    scaled by n/5; losses once 2 fingertips have touched); until 2 fingertips have touched, 100 x
    the decrease of the distance from the superquadric centre to the hand's approach line (the
    hand z line through the planned grasp's `axis_point`, so the distance is 0 at the planned
    grasp: `GraspPose`).

    ## Starting State

    The object in its first resting pose, the paper's "graspable configuration" (standing as
    modelled; the flat pudding box on a long narrow face, the drill on its battery base, where the
    hand can close around them; `resting_pose="any"`: one of its stable resting poses,
    uniformly), yaw uniform in [0, 2 pi), x and y uniform in
    `object_x_range`, `object_y_range`, settled; the hand open (thumb opposed) 5 cm before the
    planned grasp pose. Placements without a grasp or an IK solution are redrawn, at most
    `max_reset_attempts` times, then `PlanningError`.

    ## Episode End

    Terminated with `info["termination"]`: `"success"` (object 10 cm above its start height),
    `"object_fell"` (below the table top), `"object_moved"` (3 cm below its start height; MSO
    objects also when tilted >= 85 degrees), `"ik_failure"` (the IK solution is more than 3 cm
    from the target); it is None while the episode runs. With `ik_failure="hold"` an action that
    would move the target out of reach leaves the target (and the arm) where they were instead,
    and no episode ends by `"ik_failure"`: a policy cannot end its episode early that way (with
    the authors' `"terminate"`, SAC learned to, since that end carries no penalty). Truncated
    after `max_episode_steps` steps. `info["is_success"]` is given on every step,
    `info["object"]` names the episode's object.

    ## Arguments

    `obj` (an object name or MJCF path, a list of them, or a set of `object_sets()` such as
    `"ycb_video"` or `"procedural"`: one is drawn per episode), `grasp_planner` (`"superquadrics"`,
    `"vgn"`, or a `GraspPlanner` / `ViewGraspPlanner`), `vgn_weights` (with `"vgn"`: the path of
    VGN's `vgn_conv.pth`; None: `$ICUB_GRASP_VGN_WEIGHTS`), `obs_mode` (`"state"`, `"pixels"`),
    `privileged` (False), `hand_frame`
    (False), `ik_failure` (`"terminate"`, `"hold"`),
    `max_episode_steps` (2000), `render_mode` (None, `"rgb_array"`, `"human"`), `image_size`
    ((224, 224), pixel observations), `object_x_range`, `object_y_range` (world metres; default
    `OBJECT_AREA`), `max_reset_attempts` (10), `resting_pose` (`"first"`, `"any"`). Through
    `gym.make`, `max_episode_steps` is the TimeLimit wrapper's (truncation without the -1); pass it
    to the class for the env's own limit.

    ## Grasp planners

    `"superquadrics"` (Vezzani et al. 2017) fits a superquadric to the head camera's object cloud
    and plans hand poses on it (docs/task.md section 3), preferring poses that do not hold a tall
    object from above and moving the palm on to the cloud where the superquadric's face stands
    off a non-convex object (the T-shaped drill). `"vgn"` (Breyer et al., CoRL 2020, the
    paper's second planner) fuses the head camera's depth into VGN's 0.3 m TSDF, runs VGN's network
    (its published weights, a file you download: `vgn_conv.pth` of the repository ethz-asl/vgn,
    BSD 3-Clause, copyright ETHZ ASL; never shipped here) and maps its parallel-jaw grasps to
    hand poses (palm towards the object, thumb opposing the fingers across the jaw); the same IK
    and pregrasp steps follow (`envs/vgn_planner.py` documents each choice). A missing or wrong
    weights file is a one-line `WeightsFileError` (an `InvalidArgumentError`) at construction.
    VGN finds no grasp on the lying pudding box (`resting_pose="any"`: both its faces are wider
    than VGN's 8 cm gripper), so such resets end in `PlanningError`.

    ## Physics

    Contacts, forces and gaze are set for physical outcomes, not copied from the authors' values
    (the robot model's README has the figures; `python benchmarks/grasp_physics.py` measures them):
    the elliptic friction cone with stiff contact parameters keeps fingertips within about 1 mm of
    the surface (the authors' pyramidal cone let them sink 9-12 mm); each hand motor's force is
    bounded (0.05 N m, about 0.8 N at a fingertip) and the arm servos' too, so the hand's
    full-close squeeze stays under 50 N on the paper objects (the arm pushing the thumb onto a
    flat object can add to it) (a scripted grasp pressed with 120-200 N before) while a good
    grasp still lifts the 1.13 kg bleach bottle; the torso, upper arm, forearm and wrist collide
    with the table and the object, and the thumb with the fingers. The head keeps the object's
    estimated centre at the image centre: aimed at reset and re-aimed every step, so the torso's
    motion does not carry the object out of the head camera's view.

    ## Vectorised use

    `gymnasium.vector.SyncVectorEnv` works as is, and so does `AsyncVectorEnv` (through
    `gym.make_vec(..., vectorization_mode="async")`): the head camera makes its GL context on the
    first render, in the worker. With EGL, a process that has already rendered (reset an env) must
    not fork workers, since EGL does not survive a fork: such a worker stops with an error saying
    so; start the workers with `context="spawn"` there.

    ## Version History

    - v0: first version.
    """

    metadata: ClassVar[dict] = {"render_modes": list(arguments.RENDER_MODES), "render_fps": 40}
    max_return: ClassVar[float] = MAX_RETURN  # no episode returns more (agents bound Q with it)

    def __init__(
        self,
        obj: str | Path | list[str | Path] = "mustard_bottle",
        grasp_planner: str | GraspPlanner | ViewGraspPlanner = "superquadrics",
        obs_mode: str = "state",
        privileged: bool = False,
        hand_frame: bool = False,
        elapsed: bool = False,
        ik_failure: str = "terminate",
        max_episode_steps: int = 2000,
        render_mode: str | None = None,
        image_size: tuple[int, int] = (224, 224),
        object_x_range: tuple[float, float] = OBJECT_AREA["x"],
        object_y_range: tuple[float, float] = OBJECT_AREA["y"],
        max_reset_attempts: int = 10,
        resting_pose: str = "first",
        vgn_weights: str | Path | None = None,
    ):
        arguments.choice("obs_mode", obs_mode, OBS_MODES)
        arguments.choice("resting_pose", resting_pose, RESTING_POSE_MODES)
        arguments.choice("ik_failure", ik_failure, IK_FAILURE_MODES)
        self._holds_target = ik_failure == "hold"
        self.obs_mode, self.render_mode = obs_mode, arguments.render_mode(render_mode)
        self.privileged = arguments.flag("privileged", privileged)
        self.hand_frame = arguments.flag("hand_frame", hand_frame)
        self.elapsed = arguments.flag("elapsed", elapsed)
        self.max_episode_steps = arguments.positive_int("max_episode_steps", max_episode_steps)
        self.max_reset_attempts = arguments.positive_int("max_reset_attempts", max_reset_attempts)
        self.image_size = arguments.image_size(image_size)
        self.planner = arguments.grasp_planner(grasp_planner, vgn_weights)
        self.placement = Placement(
            arguments.band("object_x_range", object_x_range, TABLE_X),
            arguments.band("object_y_range", object_y_range, TABLE_Y),
            TABLE_TOP_Z,
            resting_pose,
        )
        self.object_names = arguments.object_choices(obj)
        self._assets: dict[str, ObjectAsset] = {}
        if not arguments.is_object_set(obj):  # named sets are resolved (built) on first draw
            for name in self.object_names:
                self._asset(name)
        self.frame_skip = FRAME_SKIP
        self.action_space = action_space(ICUB)
        self.observation_space = observation_space(
            ICUB, obs_mode, self.privileged, self.image_size, self.hand_frame, self.elapsed
        )
        self._scenes: dict[str, tuple[Scene, mujoco.MjData]] = {}
        self._camera: HeadCamera | None = None
        self._viewer = None
        self._frames = FrameHistory(self.image_size)
        self._switch_to(self.object_names[0])

    # -- scene management ---------------------------------------------------------------------

    def _asset(self, name: str) -> ObjectAsset:
        """The library entry of `name`, resolved once."""
        if name not in self._assets:
            self._assets[name] = resolve(name)
        return self._assets[name]

    def _switch_to(self, name: str) -> None:
        """Make `name`'s scene current (compiled once per env, then reused)."""
        if name not in self._scenes:
            scene = compose_scene(self._asset(name).mjcf_path, RENDER_SIZE)
            self._scenes[name] = (scene, mujoco.MjData(scene.model))
        if getattr(self, "object_name", None) == name:
            return
        self.object_name = name
        self.rule = rule_for(self._asset(name).source, TABLE_TOP_Z)
        self._checks_tilt = math.isfinite(self.rule.tilt_limit)
        scene, self.data = self._scenes[name]
        self.scene, self.model = scene, scene.model
        self._ik_data = mujoco.MjData(scene.ik_model)
        self._touch = FingertipTouch(scene.model, scene.ids.fingertip_geoms, scene.ids.object_body)
        ranges = scene.model.actuator_ctrlrange[scene.ids.hand_actuators]
        self._mapping = ActionMapping(ICUB.motors, ranges[:, 0], ranges[:, 1])
        self.close_renderers()
        pixels = self.image_size if self.obs_mode == "pixels" else None
        self._camera = HeadCamera(scene.model, scene.ids.head_camera, pixels)
        self._starter = EpisodeStarter(scene, self._camera, self.planner, self.placement)
        self._ik = self._starter.ik
        ids = scene.ids
        self._obj_z = ids.object_qpos.start + 2
        self._hand, self._arm = _index(ids.hand_actuators), _index(ids.arm_actuators)
        # views into this scene's MjData (its buffers never move), read every step
        self._qpos, self._ctrl = self.data.qpos, self.data.ctrl
        self._lengths = self.data.actuator_length
        self._hand_pos, self._hand_mat = (
            self.data.site_xpos[ids.hand_site],
            self.data.site_xmat[ids.hand_site],
        )
        self._object_mat = self.data.xmat[ids.object_body]
        gaze = (ids.head_camera, ids.gaze_qpos, ids.gaze_range, ids.gaze_actuators)
        self._gaze = GazeTracker(scene.model, self.data, *gaze)  # re-aims the head each step

    # -- gymnasium API ------------------------------------------------------------------------

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """Draw an object, place it, plan the grasp and bring the hand 5 cm before it."""
        super().reset(seed=seed)
        self._begin(self._start_episode())
        if self.obs_mode == "pixels":
            self._frames.reset(self._camera.frame(self.data))
        return self._observation(self._touch(self.data), *self._hand_pose()), self._info(None)

    def _start_episode(self) -> EpisodeStart:
        """Draw an object and run the reset procedure; with several objects, a few draws."""
        names = self.object_names
        for _ in range(OBJECT_DRAWS if len(names) > 1 else 1):
            self._switch_to(names[int(self.np_random.integers(len(names)))])
            try:
                return self._starter.start(
                    self.data,
                    self._ik_data,
                    self.np_random,
                    self._asset(self.object_name),
                    self.max_reset_attempts,
                )
            except PlanningError as exc:
                error = exc
        raise error

    def _begin(self, start: EpisodeStart) -> None:
        """Record the episode's start: targets, the object's initial pose, reward memories."""
        data = self.data
        self.episode_start = start
        self._gaze.fixate(start.center)  # the head camera keeps it at the image centre
        self._target = np.concatenate([start.start.position, matrix_to_ypr(start.start.rotation)])
        self._target_pos, self._target_ypr = self._target[:3], self._target[3:]
        self._arm_q, self._ik_q = start.arm_q.copy(), np.empty_like(start.arm_q)
        self._target_quat = ypr_to_quat(self._target_ypr)
        self._ik_error = self._ik.solve(  # the start's residual error, without moving the arm
            self._ik_data, self._target_pos, self._target_quat, self._arm_q, max_iters=0
        ).pos_error
        self._initial_height = float(data.qpos[self._obj_z])
        self._up_body = up_in_body(self._object_mat)
        self._prev_contacts = self._touch.flags(data).count(1.0)
        self._touched_two = self._prev_contacts >= 2
        self._center = start.center.tolist()  # read every step, as floats
        self._axis_point = start.grasp.axis_point.tolist()
        self._prev_axis = self._axis_distance(*self._hand_pose())
        self._steps = 0

    def step(self, action: np.ndarray):
        """Apply one action for `frame_skip` physics steps; reward and ends as in the class doc."""
        data = self.data
        scaled = self._mapping.scale(action)
        cartesian = scaled[:6]
        if np.count_nonzero(cartesian):  # an unchanged target keeps its solution (and error)
            reached = self._ik_error
            self._target += cartesian
            self._track_target()
            if self._holds_target and self._ik_error > self.rule.ik_tolerance:
                self._target -= cartesian  # out of reach: the target and the arm stay put
                self._ik_error = reached
        self._ctrl[self._hand] = self._mapping.finger_targets(scaled, self._lengths[self._hand])
        prev_height = self._qpos[self._obj_z]
        mujoco.mj_step(self.model, data, nstep=self.frame_skip)
        self._gaze.track()  # neck servo targets only
        self._steps += 1

        touch = self._touch.flags(data)
        n_contacts = touch.count(1.0)
        self._touched_two = self._touched_two or n_contacts >= 2
        height = float(self._qpos[self._obj_z])
        tilt = tilt_angle(self._up_body, self._object_mat) if self._checks_tilt else 0.0
        termination = self.rule.reason(height, self._initial_height, tilt, self._ik_error)
        truncated = termination is None and self._steps >= self.max_episode_steps
        hand_pos, hand_mat = self._hand_pose()
        axis = self._prev_axis if self._touched_two else self._axis_distance(hand_pos, hand_mat)
        reward = step_reward(
            n_contacts=n_contacts,
            prev_n_contacts=self._prev_contacts,
            height_change=height - prev_height,
            touched_two=self._touched_two,
            axis_distance=axis,
            prev_axis_distance=self._prev_axis,
            termination=termination,
            truncated=truncated,
        )
        self._prev_contacts, self._prev_axis = n_contacts, axis
        if self.obs_mode == "pixels":
            self._frames.push(self._camera.frame(data))
        if self.render_mode == "human":
            self.render()
        info = self._info(termination)
        info["ik_error"] = self._ik_error
        obs = self._observation(np.array(touch), hand_pos, hand_mat)
        return obs, reward, termination is not None, truncated, info

    def _track_target(self) -> None:
        """One warm-started IK step to the cartesian target; the arm servos take it unless failed.

        The step runs from the last solution (the arm's servo targets).
        """
        q = self._ik_q
        q[:] = self._arm_q
        ypr_to_quat(self._target_ypr, out=self._target_quat)
        self._ik_error = self._ik.track(self._ik_data, self._target_pos, self._target_quat, q)
        if self._ik_error <= self.rule.ik_tolerance:
            self._arm_q, self._ik_q = q, self._arm_q
            self._ctrl[self._arm] = q

    # -- observation helpers ------------------------------------------------------------------

    def _hand_pose(self) -> tuple[list[float], list[float]]:
        """The hand site's position and row-major rotation as lists, read once per step."""
        return self._hand_pos.tolist(), self._hand_mat.tolist()

    def _axis_distance(self, hand_pos: list[float], hand_mat: list[float]) -> float:
        """Distance of the superquadric centre from the planned grasp's approach line."""
        return approach_axis_distance(self._center, hand_pos, hand_mat, self._axis_point)

    def _observation(
        self, touch: np.ndarray, hand_pos: list[float], hand_mat: list[float]
    ) -> dict[str, np.ndarray]:
        """The observation dict; the hand's pose as lists of its site position and rotation."""
        data = self.data
        obs = {
            "cartesian": cartesian_pose(hand_pos, hand_mat),
            "joints": self._lengths[self._hand].copy(),
            "touch": touch,
            "superquadric_center": self.episode_start.center.copy(),
        }
        if self.hand_frame:
            obs["center_in_hand"] = center_in_hand(self._center, hand_pos, hand_mat)
            obs["hand_rotation"] = self._hand_mat.reshape(9).copy()
        if self.elapsed:
            obs["elapsed"] = np.array([self._steps / ELAPSED_UNIT])
        if self.obs_mode == "pixels":
            obs["pixels"] = self._frames.frames.copy()
        if self.privileged:
            obs["object_pose"] = data.qpos[self.scene.ids.object_qpos].copy()
        return obs

    def _info(self, termination: str | None) -> dict[str, Any]:
        return {
            "is_success": termination == "success",
            "termination": termination,
            "object": self.object_name,
        }

    # -- task facts for scripted policies -----------------------------------------------------

    @property
    def grasp_pose(self) -> GraspPose:
        """The planned grasp pose of this episode (of the `r_hand_dh_frame`)."""
        return self.episode_start.grasp

    @property
    def action_mapping(self) -> ActionMapping:
        """The scaling between normalised actions and physical increments of the current scene."""
        return self._mapping

    @property
    def cartesian_target(self) -> np.ndarray:
        """The current cartesian target: position (3) + yaw, pitch, roll (3)."""
        return self._target.copy()

    # -- rendering ----------------------------------------------------------------------------

    def render(self) -> np.ndarray | None:
        """An RGB image from a camera facing the robot ("rgb_array"), or a window ("human")."""
        if self.render_mode is None:
            gym.logger.warn(
                "render() without a render_mode: pass render_mode='rgb_array' or 'human'"
            )
            return None
        if self._viewer is None:
            self._viewer = SceneViewer(self.model, self.data, self.render_mode)
        return self._viewer.render(self.data)

    def close_renderers(self) -> None:
        """Free the GL contexts of the current scene."""
        if self._camera is not None:
            self._camera.close()
            self._camera = None
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None

    def close(self) -> None:
        """Free the GL contexts."""
        self.close_renderers()
