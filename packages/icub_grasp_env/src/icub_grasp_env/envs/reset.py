"""The episode start (docs/task.md section 3): place and settle the object, plan a grasp from the
head camera, bring the hand by IK to 10 cm, then 5 cm, before the grasp. When the arm cannot take
a grasp (no IK solution, or the hand touches the object), the planner's next candidate is tried,
each from a few IK start postures; the placement is resampled only when none works."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from icub_grasp_env.envs.camera import HeadCamera
from icub_grasp_env.envs.gaze import look_at
from icub_grasp_env.envs.grasp_planners import GraspPlanner, ViewGraspPlanner, grasp_candidates
from icub_grasp_env.envs.placement import Placement
from icub_grasp_env.envs.scene import Scene
from icub_grasp_env.envs.views import SceneViews
from icub_grasp_env.errors import PlanningError
from icub_grasp_env.objects import ObjectAsset
from icub_grasp_env.planning import GraspPose, IKSolver, pregrasp_pose
from icub_grasp_env.robot.description import ICUB

FAR_PREGRASP = 0.10  # m before the grasp: the first IK target
NEAR_PREGRASP = 0.05  # m before the grasp: where the policy starts
LINE_WAYPOINTS = 5  # IK solves along the straight line from the far to the near pregrasp pose
SETTLE_CHUNK = 10  # physics steps between two checks of the object's speed
SETTLE_MAX_STEPS = 400  # at most 2 s of settling
SETTLE_SPEED = 0.01  # m/s and rad/s below which the object is at rest
HOLD_STEPS = 20  # physics steps that let the arm's position servos take the pregrasp posture
MIN_POINTS = 30  # fewer object pixels than this: the camera does not see the object
RESET_IK_ITERS = 200
START_TOLERANCE = 0.01  # m: the pregrasp IK must be this close, or the first steps' IK fails
SCREEN_ITERS = 50  # IK iterations after which a target still SCREEN_ERROR away is given up
SCREEN_ERROR = 0.08  # m; of the targets that far after 50 iterations, next to none get in reach


@dataclass(frozen=True)
class EpisodeStart:
    """What the planner gave for this episode and where the hand starts."""

    grasp: GraspPose
    center: np.ndarray  # the planner's object centre estimate (3,)
    start: GraspPose  # the near pregrasp pose: the first cartesian target
    arm_q: np.ndarray  # arm + torso joint values at the start


def reset_robot(scene: Scene, data: mujoco.MjData) -> None:
    """Zero the state and put the robot in its initial posture, servos holding it."""
    mujoco.mj_resetData(scene.model, data)
    data.qpos[:] = scene.initial_qpos
    data.ctrl[:] = scene.initial_ctrl


def settle(model: mujoco.MjModel, data: mujoco.MjData, qvel: slice) -> None:
    """Step the physics until the object is at rest (bounded)."""
    for _ in range(SETTLE_MAX_STEPS // SETTLE_CHUNK):
        mujoco.mj_step(model, data, nstep=SETTLE_CHUNK)
        if np.max(np.abs(data.qvel[qvel])) < SETTLE_SPEED:
            return


def _touches_object(scene: Scene, data: mujoco.MjData) -> bool:
    """True when any robot geom is in contact with the object."""
    bodies = scene.model.geom_bodyid[data.contact.geom]
    is_object = bodies == scene.ids.object_body
    other = np.where(is_object[:, 0], bodies[:, 1], bodies[:, 0])
    return bool(np.any(is_object.any(axis=1) & (other != 0)))


def _arm_posture(scene: Scene, moved: dict[str, float]) -> np.ndarray:
    """The initial arm + torso joint values (IK order) with the `moved` joints set."""
    q = scene.initial_qpos[scene.ids.arm_qpos].copy()
    names = [scene.model.joint(j).name for j in scene.ids.arm_joints]
    for name, value in moved.items():
        q[names.index(name)] = value
    return q


class EpisodeStarter:
    """Runs the reset procedure on one scene with bounded retries."""

    def __init__(
        self,
        scene: Scene,
        camera: HeadCamera,
        planner: GraspPlanner | ViewGraspPlanner,
        placement: Placement,
    ):
        self.scene, self.camera, self.planner, self.placement = scene, camera, planner, placement
        ids = scene.ids
        self.object_geoms = np.flatnonzero(scene.model.geom_bodyid == ids.object_body)
        self.ik = IKSolver(scene.ik_model, ICUB.end_effector, ICUB.arm_joints)
        parked = [scene.model.joint(name).id for name in ICUB.parked_arm]
        self._parked_qpos = scene.model.jnt_qposadr[parked]
        self._parked_ctrl = np.array([scene.model.actuator(name).id for name in ICUB.parked_arm])
        self._parked = np.array(list(ICUB.parked_arm.values()))
        self._ik_starts = [_arm_posture(scene, moved) for moved in ICUB.ik_starts]

    def _gaze(self, data: mujoco.MjData, target: np.ndarray) -> None:
        """Turn the head camera towards `target`; the neck servos hold it."""
        ids = self.scene.ids
        q = look_at(self.scene.model, data, ids.head_camera, ids.gaze_qpos, ids.gaze_range, target)
        data.ctrl[ids.gaze_actuators] = q

    def _reach(
        self, ik_data: mujoco.MjData, pose: GraspPose, q: np.ndarray, screen: bool
    ) -> np.ndarray | None:
        """Joint values putting the hand at `pose`, or None beyond the IK failure distance.

        With `screen`, a target still SCREEN_ERROR away after SCREEN_ITERS is given up early;
        the solve otherwise goes on from there, the same as one solve of RESET_IK_ITERS.
        """
        iters = RESET_IK_ITERS
        if screen:
            result = self.ik.solve(ik_data, pose.position, pose.rotation, q, max_iters=SCREEN_ITERS)
            if result.converged or result.pos_error > SCREEN_ERROR:
                return result.qpos if result.pos_error <= START_TOLERANCE else None
            q, iters = result.qpos, RESET_IK_ITERS - SCREEN_ITERS
        result = self.ik.solve(ik_data, pose.position, pose.rotation, q, max_iters=iters)
        return result.qpos if result.pos_error <= START_TOLERANCE else None

    def _try(
        self,
        data: mujoco.MjData,
        ik_data: mujoco.MjData,
        rng: np.random.Generator,
        asset: ObjectAsset,
    ) -> EpisodeStart | set[str]:
        """One placement: the episode start, or the reasons it failed."""
        scene, ids = self.scene, self.scene.ids
        reset_robot(scene, data)
        data.qpos[self._parked_qpos] = self._parked
        data.ctrl[self._parked_ctrl] = self._parked
        data.qpos[ids.object_qpos] = self.placement.sample(
            rng, asset.resting_poses, asset.resting_heights
        )
        self._gaze(data, data.qpos[ids.object_qpos][:3])
        mujoco.mj_forward(scene.model, data)
        settle(scene.model, data, ids.object_qvel)
        mujoco.mj_forward(scene.model, data)
        views = None  # a planner that fuses depth views renders them from the scene itself
        if isinstance(self.planner, ViewGraspPlanner):
            views = SceneViews(self.camera, scene.model, data, self.object_geoms, ids.table_geom)
        points = (
            views.head().object_points()
            if views is not None
            else self.camera.object_points(data, self.object_geoms)
        )
        if len(points) < MIN_POINTS:
            return {"object not in the head camera's view"}
        table_height = self.placement.table_height
        planned = (
            self.planner.plan_views(views, points, table_height, rng)
            if views is not None
            else grasp_candidates(self.planner, points, table_height, rng)
        )
        if planned is None:
            return {"no grasp pose"}
        grasps, center = planned
        center = np.asarray(center, dtype=np.float64)
        reasons = set()
        for grasp in grasps:  # best first: the next when the arm cannot take one
            for q_start in self._ik_starts:
                outcome = self._pregrasp(data, ik_data, grasp, center, q_start)
                if isinstance(outcome, str):
                    reasons.add(outcome)
                    continue
                mujoco.mj_step(scene.model, data, nstep=HOLD_STEPS)
                mujoco.mj_forward(scene.model, data)
                return EpisodeStart(grasp, center, pregrasp_pose(grasp, NEAR_PREGRASP), outcome)
        return reasons

    def _pregrasp(
        self,
        data: mujoco.MjData,
        ik_data: mujoco.MjData,
        grasp: GraspPose,
        center: np.ndarray,
        q: np.ndarray,
    ) -> np.ndarray | str:
        """Arm joints 5 cm before `grasp` (IK from `q` along the line from 10 cm), or why not."""
        scene, ids = self.scene, self.scene.ids
        line = np.linspace(FAR_PREGRASP, NEAR_PREGRASP, LINE_WAYPOINTS)
        for i, distance in enumerate(line):  # a cold start is screened; the rest warm-start
            q = self._reach(ik_data, pregrasp_pose(grasp, float(distance)), q, screen=i == 0)
            if q is None:
                return f"no IK solution {distance * 100:.0f} cm before the grasp"
        data.qpos[ids.arm_qpos] = q
        data.ctrl[ids.arm_actuators] = q
        data.qvel[:] = 0.0
        self._gaze(data, center)
        mujoco.mj_forward(scene.model, data)
        if _touches_object(scene, data):
            return "the hand touches the object at the pregrasp pose"
        return q

    def start(
        self,
        data: mujoco.MjData,
        ik_data: mujoco.MjData,
        rng: np.random.Generator,
        asset: ObjectAsset,
        max_attempts: int,
    ) -> EpisodeStart:
        """Place, settle, plan and pre-grasp; PlanningError after `max_attempts` failed tries."""
        reasons: set[str] = set()
        for _ in range(max_attempts):
            outcome = self._try(data, ik_data, rng, asset)
            if isinstance(outcome, EpisodeStart):
                return outcome
            reasons |= outcome
        raise PlanningError(
            f"no grasp for object {asset.name!r} after {max_attempts} placements "
            f"({'; '.join(sorted(reasons))}); widen the placement ranges or raise "
            "max_reset_attempts"
        )
