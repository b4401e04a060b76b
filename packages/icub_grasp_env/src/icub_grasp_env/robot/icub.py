"""The iCub body converted from icub-models with asset_convert, fitted with the articulated hand.

`build_robot(out_dir)` writes a model folder: `robot.xml` (body + hand + actuators + head
camera), the converter's `body.xml`, `assets/`, `README.md` (the converter's provenance plus the
steps below) and the CC BY-SA 4.0 `LICENSE` of icub-models.
"""

from __future__ import annotations

import importlib.metadata
from pathlib import Path

import icub_models
import mujoco
import numpy as np
from asset_convert.urdf import convert_urdf

from icub_grasp_env.robot.hand import add_hand
from icub_grasp_env.robot.physics import TIMESTEP, apply_physics_options
from icub_grasp_env.robot.spec_tables import (
    ARM_JOINTS,
    BODY_JOINT_KP,
    HEAD_CAMERA_FOVY,
    NECK_JOINTS,
    ROBOT_ROOT_Z,
)

SOURCE_MODEL = "iCubGazeboV2_5"
DROPPED_JOINTS: tuple[str, ...] = ("r_hip_pitch", "l_hip_pitch", "l_shoulder_pitch")
"""Legs and left arm are removed with their subtrees; every other kept joint is articulated."""

FACE_BUDGET = 30_000
"""Total visual mesh faces after decimation (the source body has ~110k without legs/left arm)."""

HAND_LINK = "r_hand"
END_EFFECTOR = "r_hand_dh_frame"

HEAD_CAMERA_POS = (-0.10, 0.0, 0.335)
"""Head camera in the root frame at zero neck angles: between the eyes, in front of the face."""

ARMATURE_PER_KP = 3e-4
"""Joint armature = kp * this (s^2): keeps kp * dt^2 / armature small, so 5 ms steps stay stable."""

DAMPRATIO = 1.0
"""Critical damping of the body's position servos."""


def model_options() -> dict[str, object]:
    """The build options that decide the generated model (part of the cache key)."""
    return {
        "source": SOURCE_MODEL,
        "icub_models": importlib.metadata.version("icub-models"),
        "drop": list(DROPPED_JOINTS),
        "max_faces": FACE_BUDGET,
        "head_camera": list(HEAD_CAMERA_POS),
        "timestep": TIMESTEP,
    }


def _strip_body_geometry(spec: mujoco.MjSpec) -> None:
    """Remove collision geoms (the body collides with nothing) and the rigid hand's mesh."""
    hand_meshes = set()
    for geom in list(spec.geoms):
        is_collision = geom.classname.name == "collision"
        on_hand = geom.parent.name == HAND_LINK
        if on_hand:
            hand_meshes.add(geom.meshname)
        if is_collision or on_hand:
            spec.delete(geom)
    used = {g.meshname for g in spec.geoms}
    for mesh in list(spec.meshes):
        if mesh.name in hand_meshes - used:
            spec.delete(mesh)


def _add_body_actuators(spec: mujoco.MjSpec) -> None:
    """Critically damped position servos on torso, right arm and neck, ctrlrange = joint range."""
    for name in ARM_JOINTS + NECK_JOINTS:
        joint = spec.joint(name)
        kp = BODY_JOINT_KP[name]
        joint.armature = kp * ARMATURE_PER_KP
        act = spec.add_actuator(
            name=name,
            trntype=mujoco.mjtTrn.mjTRN_JOINT,
            target=name,
            ctrlrange=list(joint.range),
            ctrllimited=mujoco.mjtLimited.mjLIMITED_TRUE,
        )
        act.set_to_position(kp=kp, dampratio=DAMPRATIO)


def _add_head_camera(spec: mujoco.MjSpec, head_pose_in_root: np.ndarray) -> None:
    """Camera `head_camera` at the eyes, looking forward (-x of the root) at zero neck angles."""
    rot_root = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])  # columns x, y, z
    rot = head_pose_in_root[:3, :3].T @ rot_root
    pos = head_pose_in_root[:3, :3].T @ (np.asarray(HEAD_CAMERA_POS) - head_pose_in_root[:3, 3])
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, rot.ravel())
    spec.body("head").add_camera(name="head_camera", pos=pos, quat=quat, fovy=HEAD_CAMERA_FOVY)


def _root_pose(model: mujoco.MjModel, body: str) -> np.ndarray:
    """4x4 pose of `body` in the root frame at qpos0 (the root sits at z = ROBOT_ROOT_Z)."""
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    pose = np.eye(4)
    pose[:3, :3] = data.body(body).xmat.reshape(3, 3)
    pose[:3, 3] = data.body(body).xpos - np.array([0.0, 0.0, ROBOT_ROOT_Z])
    return pose


def finish_robot(spec: mujoco.MjSpec) -> mujoco.MjSpec:
    """The converted body turned into the task's robot: root at z=1, hand, actuators, camera."""
    spec.modelname = "icub_right_hand_grasp"
    # the converter's bodies carry explicit inertials; the hand's bodies take theirs from geoms
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_AUTO
    spec.body("root_link").pos = [0.0, 0.0, ROBOT_ROOT_Z]
    for body in spec.bodies:
        body.gravcomp = 1.0  # the real robot's controllers compensate gravity
    _strip_body_geometry(spec)
    site = spec.site(END_EFFECTOR)
    add_hand(spec, spec.body(HAND_LINK), np.array(site.pos), np.array(site.quat))
    _add_body_actuators(spec)
    _add_head_camera(spec, _root_pose(spec.compile(), "head"))
    apply_physics_options(spec)
    return spec


README_STEPS = """
## Robot build (icub_grasp_env.robot)

`body.xml` above is the converter's output; `robot.xml` is the task's robot, made from it with
MjSpec by `icub_grasp_env.robot.icub.finish_robot`:

1. Root body fixed at z = {root_z} m; gravity compensation on every body.
2. All collision geoms of the body removed (arm, torso and head collide with nothing); the rigid
   right-hand mesh removed.
3. Articulated right hand (SPEC section 2) attached to `r_hand` at `r_hand_dh_frame`: palm box,
   20 hinges, capsule phalanges, fingertip geoms (friction 3.5, condim 4), touch sensors, 9
   tendon-coupled position motors.
4. Position actuators on {n_act} torso/arm/neck joints (kp 100..990, critically damped,
   ctrlrange = joint range, armature = kp x {armature:g}).
5. Head camera `head_camera` (fovy {fovy} deg); solver options of SPEC section 2; no shadows.
"""


def build_robot(out_dir: Path) -> Path:
    """Convert the source URDF into `out_dir` (must not exist) and write robot.xml; returns it."""
    urdf = Path(icub_models.get_model_file(SOURCE_MODEL))
    conversion = convert_urdf(urdf, out_dir, drop=DROPPED_JOINTS, max_faces=FACE_BUDGET)
    spec = finish_robot(mujoco.MjSpec.from_file(str(conversion.mjcf_path)))
    body_xml = out_dir / "body.xml"
    conversion.mjcf_path.rename(body_xml)
    robot_xml = out_dir / "robot.xml"
    robot_xml.write_text(spec.to_xml())
    readme = out_dir / "README.md"
    steps = README_STEPS.format(
        root_z=ROBOT_ROOT_Z,
        n_act=len(ARM_JOINTS + NECK_JOINTS),
        armature=ARMATURE_PER_KP,
        fovy=HEAD_CAMERA_FOVY,
    )
    readme.write_text(readme.read_text().replace("robot.xml", "body.xml") + steps)
    return robot_xml
