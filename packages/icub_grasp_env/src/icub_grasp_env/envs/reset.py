"""The episode start of SPEC 4: place and settle the object, plan a grasp from the head camera,
bring the hand by IK to 10 cm, then 5 cm, before the grasp; resample the placement on failure."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from icub_grasp_env.envs.camera import HeadCamera
from icub_grasp_env.envs.gaze import look_at
from icub_grasp_env.envs.grasp_planners import GraspPlanner
from icub_grasp_env.envs.placement import Placement
from icub_grasp_env.envs.scene import Scene
from icub_grasp_env.envs.termination import IK_TOLERANCE
from icub_grasp_env.errors import PlanningError
from icub_grasp_env.objects import ObjectAsset
from icub_grasp_env.planning import GraspPose, IKSolver, pregrasp_pose

FAR_PREGRASP = 0.10  # m before the grasp: the first IK target
NEAR_PREGRASP = 0.05  # m before the grasp: where the policy starts
LINE_WAYPOINTS = 5  # IK solves along the straight line from the far to the near pregrasp pose
SETTLE_CHUNK = 10  # physics steps between two checks of the object's speed
SETTLE_MAX_STEPS = 400  # at most 2 s of settling
SETTLE_SPEED = 0.01  # m/s and rad/s below which the object is at rest
HOLD_STEPS = 20  # physics steps that let the arm's position servos take the pregrasp posture
MIN_POINTS = 30  # fewer object pixels than this: the camera does not see the object
RESET_IK_ITERS = 200
PARKED_ARM = {"torso_pitch": 0.0, "r_shoulder_pitch": 0.0, "r_shoulder_roll": 0.4, "r_elbow": 0.3}
"""Where the arm waits while the object is put down and seen: hanging beside the body, clear of the
table, the placement area and the head camera's view."""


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


class EpisodeStarter:
    """Runs the reset procedure on one scene with bounded retries."""

    def __init__(
        self, scene: Scene, camera: HeadCamera, planner: GraspPlanner, placement: Placement
    ):
        self.scene, self.camera, self.planner, self.placement = scene, camera, planner, placement
        ids = scene.ids
        self.object_geoms = np.flatnonzero(scene.model.geom_bodyid == ids.object_body)
        self.ik = IKSolver(scene.model, ids.hand_site, ids.arm_joints)
        parked = [scene.model.joint(name).id for name in PARKED_ARM]
        self._parked_qpos = scene.model.jnt_qposadr[parked]
        self._parked_ctrl = np.array([scene.model.actuator(name).id for name in PARKED_ARM])
        self._parked = np.array(list(PARKED_ARM.values()))

    def _gaze(self, data: mujoco.MjData, target: np.ndarray) -> None:
        """Turn the head camera towards `target`; the neck servos hold it."""
        ids = self.scene.ids
        q = look_at(self.scene.model, data, ids.head_camera, ids.gaze_qpos, ids.gaze_range, target)
        data.ctrl[ids.gaze_actuators] = q

    def _reach(self, ik_data: mujoco.MjData, pose: GraspPose, q: np.ndarray) -> np.ndarray | None:
        """Joint values putting the hand at `pose`, or None beyond the IK failure distance."""
        result = self.ik.solve(ik_data, pose.position, pose.rotation, q, max_iters=RESET_IK_ITERS)
        return result.qpos if result.pos_error <= IK_TOLERANCE else None

    def _try(
        self,
        data: mujoco.MjData,
        ik_data: mujoco.MjData,
        rng: np.random.Generator,
        asset: ObjectAsset,
    ) -> EpisodeStart | str:
        """One attempt: the episode start, or the reason it failed."""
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
        points = self.camera.object_points(data, self.object_geoms)
        if len(points) < MIN_POINTS:
            return "object not in the head camera's view"
        planned = self.planner.plan(points, self.placement.table_height, rng)
        if planned is None:
            return "no grasp pose"
        grasp, center = planned
        q = scene.initial_qpos[ids.arm_qpos]
        for distance in np.linspace(FAR_PREGRASP, NEAR_PREGRASP, LINE_WAYPOINTS):
            q = self._reach(ik_data, pregrasp_pose(grasp, float(distance)), q)
            if q is None:
                return f"no IK solution {distance * 100:.0f} cm before the grasp"
        data.qpos[ids.arm_qpos] = q
        data.ctrl[ids.arm_actuators] = q
        data.qvel[:] = 0.0
        self._gaze(data, np.asarray(center, dtype=np.float64))
        mujoco.mj_forward(scene.model, data)
        if _touches_object(scene, data):
            return "the hand touches the object at the pregrasp pose"
        mujoco.mj_step(scene.model, data, nstep=HOLD_STEPS)
        mujoco.mj_forward(scene.model, data)
        start = pregrasp_pose(grasp, NEAR_PREGRASP)
        return EpisodeStart(grasp, np.asarray(center, dtype=np.float64), start, q)

    def start(
        self,
        data: mujoco.MjData,
        ik_data: mujoco.MjData,
        rng: np.random.Generator,
        asset: ObjectAsset,
        max_attempts: int,
    ) -> EpisodeStart:
        """Place, settle, plan and pre-grasp; PlanningError after `max_attempts` failed tries."""
        reasons = []
        for _ in range(max_attempts):
            outcome = self._try(data, ik_data, rng, asset)
            if isinstance(outcome, EpisodeStart):
                return outcome
            reasons.append(outcome)
        raise PlanningError(
            f"no grasp for object {asset.name!r} after {max_attempts} placements "
            f"({'; '.join(sorted(set(reasons)))}); widen the placement ranges or raise "
            "max_reset_attempts"
        )
