"""The task scene per object: robot + table (icub_grasp_env.robot) + the object on a free joint."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from icub_grasp_env.errors import ModelBuildError
from icub_grasp_env.planning import chain_model
from icub_grasp_env.robot import add_object, scene_spec, set_initial_posture
from icub_grasp_env.robot.description import ICUB, tip_geom
from icub_grasp_env.robot.scene import OBJECT_BODY, OBJECT_JOINT

TABLE_GEOM = "table"


def _id(model: mujoco.MjModel, kind: mujoco.mjtObj, name: str) -> int:
    index = mujoco.mj_name2id(model, kind, name)
    if index < 0:
        raise ModelBuildError(f"the scene has no {kind.name[6:].lower()} named {name!r}")
    return index


@dataclass(frozen=True)
class SceneIds:
    """Every index the env needs, looked up once per compiled scene."""

    hand_site: int
    head_camera: int
    table_geom: int
    object_body: int
    object_qpos: slice  # 7: position, wxyz quaternion
    object_qvel: slice  # 6
    arm_joints: np.ndarray
    arm_qpos: np.ndarray
    arm_actuators: np.ndarray
    hand_actuators: np.ndarray
    fingertip_geoms: np.ndarray
    gaze_qpos: np.ndarray  # neck pitch and yaw
    gaze_range: np.ndarray
    gaze_actuators: np.ndarray

    @classmethod
    def lookup(cls, model: mujoco.MjModel) -> SceneIds:
        """Find the ids by the names of the robot contract (ARCHITECTURE.md)."""
        jnt, act, geom = (
            mujoco.mjtObj.mjOBJ_JOINT,
            mujoco.mjtObj.mjOBJ_ACTUATOR,
            mujoco.mjtObj.mjOBJ_GEOM,
        )
        arm_joints = np.array([_id(model, jnt, name) for name in ICUB.arm_joints])
        gaze_joints = np.array([_id(model, jnt, name) for name in ICUB.gaze_joints])
        free = _id(model, jnt, OBJECT_JOINT)
        qpos, qvel = model.jnt_qposadr[free], model.jnt_dofadr[free]
        return cls(
            hand_site=_id(model, mujoco.mjtObj.mjOBJ_SITE, ICUB.end_effector),
            head_camera=_id(model, mujoco.mjtObj.mjOBJ_CAMERA, ICUB.head_camera),
            table_geom=_id(model, geom, TABLE_GEOM),
            object_body=_id(model, mujoco.mjtObj.mjOBJ_BODY, OBJECT_BODY),
            object_qpos=slice(qpos, qpos + 7),
            object_qvel=slice(qvel, qvel + 6),
            arm_joints=arm_joints,
            arm_qpos=model.jnt_qposadr[arm_joints],
            arm_actuators=np.array([_id(model, act, name) for name in ICUB.arm_joints]),
            hand_actuators=np.array([_id(model, act, name) for name in ICUB.motor_names]),
            fingertip_geoms=np.array([_id(model, geom, tip_geom(f)) for f in ICUB.fingertips]),
            gaze_qpos=model.jnt_qposadr[gaze_joints],
            gaze_range=model.jnt_range[gaze_joints],
            gaze_actuators=np.array([_id(model, act, name) for name in ICUB.gaze_joints]),
        )


@dataclass(frozen=True)
class Scene:
    """A compiled scene with its ids, the robot's initial posture as qpos and ctrl vectors, and
    the IK's model: the chain from the world to the hand site (`planning.chain_model`)."""

    model: mujoco.MjModel
    ids: SceneIds
    initial_qpos: np.ndarray
    initial_ctrl: np.ndarray
    ik_model: mujoco.MjModel


def _initial_state(model: mujoco.MjModel) -> tuple[np.ndarray, np.ndarray]:
    """qpos and ctrl of the robot's initial posture (the object at its MJCF pose)."""
    data = mujoco.MjData(model)
    set_initial_posture(model, data)
    return data.qpos.copy(), data.ctrl.copy()


def compose_scene(mjcf_path: Path, offscreen_size: tuple[int, int]) -> Scene:
    """Compile robot + table + the object of `mjcf_path` (body `object`, given a free joint)."""
    spec = scene_spec()
    add_object(spec, mjcf_path, pos=(0.0, 0.0, 0.0))
    height, width = offscreen_size
    spec.visual.global_.offheight = max(spec.visual.global_.offheight, height)
    spec.visual.global_.offwidth = max(spec.visual.global_.offwidth, width)
    try:
        model = spec.compile()
    except ValueError as exc:
        raise ModelBuildError(f"the scene with object {mjcf_path} does not compile: {exc}") from exc
    qpos, ctrl = _initial_state(model)
    ik_model = chain_model(model, ICUB.end_effector)
    return Scene(model, SceneIds.lookup(model), qpos, ctrl, ik_model)
