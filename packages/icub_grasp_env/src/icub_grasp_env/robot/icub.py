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

from icub_grasp_env.converter import convert_urdf
from icub_grasp_env.robot.description import ICUB
from icub_grasp_env.robot.hand import MOTOR_TORQUE, PALM_MASS, add_hand
from icub_grasp_env.robot.physics import (
    CONTACT_SOLIMP,
    CONTACT_SOLREF,
    HAND_CONAFFINITY,
    HAND_CONTYPE,
    IMPRATIO,
    TIMESTEP,
    apply_physics_options,
    set_contact_params,
)
from icub_grasp_env.robot.spec_tables import (
    ARM_TORQUE_LIMITS,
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

HEAD_CAMERA_POS = (-0.10, 0.0, 0.335)
"""Head camera in the root frame at zero neck angles: between the eyes, in front of the face."""

EYE_TILT_DEG = 30.0
"""The head camera looks this far below the head's forward axis: the iCub's eyes tilt down, and
its neck pitches down at most 40 degrees, too little to keep an object beside the grasping hand
in view (of 140 seeded pregrasp postures, 87 needed more; with the tilt, 120 are in its reach).
The icub-models URDF has no eye joints, so the eyes are held at this tilt."""

ARMATURE_PER_KP = 3e-4
"""Joint armature = kp * this (s^2): keeps kp * dt^2 / armature small, so 5 ms steps stay stable."""

DAMPRATIO = 1.0
"""Critical damping of the body's position servos."""

COLLISION_BODIES: tuple[str, ...] = ("chest", "r_shoulder_3", "r_forearm", "r_wrist_1")
"""Bodies given a capsule fitted to their visual mesh, so the torso, upper arm, forearm and wrist
collide with the table and the object (the palm's box covers the back of the hand)."""

CAPSULE_QUANTILE = 0.9
"""Capsule radius: this quantile of the mesh vertices' distances from the fitted axis (the
largest distance would let a few protruding vertices fatten the whole capsule)."""


def model_options() -> dict[str, object]:
    """The build options that decide the generated model (part of the cache key)."""
    return {
        "source": SOURCE_MODEL,
        "icub_models": importlib.metadata.version("icub-models"),
        "drop": list(DROPPED_JOINTS),
        "max_faces": FACE_BUDGET,
        "head_camera": list(HEAD_CAMERA_POS),
        "eye_tilt_deg": EYE_TILT_DEG,
        "timestep": TIMESTEP,
        "collision_bodies": list(COLLISION_BODIES),
        "capsule_quantile": CAPSULE_QUANTILE,
    }


def _strip_body_geometry(spec: mujoco.MjSpec) -> None:
    """Remove collision geoms (the body collides with nothing) and the rigid hand's mesh."""
    hand_meshes = set()
    for geom in list(spec.geoms):
        is_collision = geom.classname.name == "collision"
        on_hand = geom.parent.name == ICUB.hand_link
        if on_hand:
            hand_meshes.add(geom.meshname)
        if is_collision or on_hand:
            spec.delete(geom)
    used = {g.meshname for g in spec.geoms}
    for mesh in list(spec.meshes):
        if mesh.name in hand_meshes - used:
            spec.delete(mesh)


def _body_points(model: mujoco.MjModel, body: str) -> np.ndarray:
    """Vertices (N, 3) of a body's visual meshes in the body frame."""
    body_id = model.body(body).id
    points = []
    for geom in np.flatnonzero(model.geom_bodyid == body_id):
        if model.geom_type[geom] != mujoco.mjtGeom.mjGEOM_MESH:
            continue
        mesh = model.geom_dataid[geom]
        start, count = model.mesh_vertadr[mesh], model.mesh_vertnum[mesh]
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, model.geom_quat[geom])
        vertices = model.mesh_vert[start : start + count].astype(float)
        points.append(vertices @ rot.reshape(3, 3).T + model.geom_pos[geom])
    return np.concatenate(points)


def fit_capsule(points: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """A capsule (segment ends, radius) along the points' principal axis, covering their extent."""
    centre = points.mean(axis=0)
    axis = np.linalg.eigh(np.cov((points - centre).T))[1][:, -1]
    along = (points - centre) @ axis
    radial = np.linalg.norm((points - centre) - np.outer(along, axis), axis=1)
    radius = float(np.quantile(radial, CAPSULE_QUANTILE))
    low, high = along.min() + radius, along.max() - radius
    if low > high:  # shorter than its width: a sphere-like capsule at the middle
        low = high = 0.5 * (along.min() + along.max())
    return centre + low * axis, centre + high * axis, radius


def _add_collision_capsules(spec: mujoco.MjSpec, model: mujoco.MjModel) -> None:
    """A capsule per COLLISION_BODIES body, fitted to its meshes, touching the table and object."""
    for name in COLLISION_BODIES:
        start, end, radius = fit_capsule(_body_points(model, name))
        geom = spec.body(name).add_geom(
            name=f"{name}_collision",
            type=mujoco.mjtGeom.mjGEOM_CAPSULE,
            fromto=[*start, *end],
            size=[radius, 0, 0],
            contype=HAND_CONTYPE,
            conaffinity=HAND_CONAFFINITY,
            group=3,
            mass=0.0,
        )
        set_contact_params(geom)


def _add_body_actuators(spec: mujoco.MjSpec) -> None:
    """Critically damped position servos on torso, right arm and neck, ctrlrange = joint range,
    the torso and arm ones bounded by ARM_TORQUE_LIMITS."""
    for name in ICUB.arm_joints + NECK_JOINTS:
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
        if name in ARM_TORQUE_LIMITS:
            act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
            act.forcerange = [-ARM_TORQUE_LIMITS[name], ARM_TORQUE_LIMITS[name]]


def _add_head_camera(spec: mujoco.MjSpec, head_pose_in_root: np.ndarray) -> None:
    """Camera `head_camera` at the eyes, looking forward (-x of the root) and EYE_TILT_DEG down
    at zero neck angles."""
    rot_root = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])  # columns x, y, z
    tilt = np.radians(EYE_TILT_DEG)
    down = np.array(  # about the camera's x axis: its view (-z) turns below the forward axis
        [[1.0, 0.0, 0.0], [0.0, np.cos(tilt), np.sin(tilt)], [0.0, -np.sin(tilt), np.cos(tilt)]]
    )
    rot = head_pose_in_root[:3, :3].T @ rot_root @ down
    pos = head_pose_in_root[:3, :3].T @ (np.asarray(HEAD_CAMERA_POS) - head_pose_in_root[:3, 3])
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, rot.ravel())
    spec.body("head").add_camera(name=ICUB.head_camera, pos=pos, quat=quat, fovy=HEAD_CAMERA_FOVY)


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
    _add_collision_capsules(spec, spec.compile())
    site = spec.site(ICUB.end_effector)
    add_hand(spec, spec.body(ICUB.hand_link), np.array(site.pos), np.array(site.quat))
    _add_body_actuators(spec)
    _add_head_camera(spec, _root_pose(spec.compile(), "head"))
    apply_physics_options(spec)
    return spec


README_STEPS = """
## Robot build (icub_grasp_env.robot)

`body.xml` above is the converter's output; `robot.xml` is the task's robot, made from it with
MjSpec by `icub_grasp_env.robot.icub.finish_robot`:

1. Root body fixed at z = {root_z} m; gravity compensation on every body.
2. The body's collision meshes and the rigid right-hand mesh removed; one capsule fitted to the
   visual mesh of each of {capsules} (principal axis, radius = the {quantile:g} quantile of
   the vertices' distances from it) collides with the table and the object.
3. Articulated right hand attached to `r_hand` at `r_hand_dh_frame`: palm box (the body's
   inertia: {palm_mass} kg as that box), 20 hinges, capsule phalanges, fingertip geoms
   (friction 3.5, condim 4), touch sensors, 9 tendon-coupled position motors with their force
   bounded at {motor_torque:g} N m; the thumb collides with the other fingers. The hand's shared
   settings sit in default classes, as in the MuJoCo Menagerie models: `hand` (joints, palm,
   touch sites, motors), `finger` and `thumb` (phalanx contact bits) with their `finger_tip` and
   `thumb_tip` (fingertip friction), `hand_marker` (the non-colliding spheres at joint 0).
4. Position actuators on {n_act} torso/arm/neck joints (kp 100..990, critically damped,
   ctrlrange = joint range, armature = kp x {armature:g}); torso and arm forces bounded
   (2 to 10 N m, `ARM_TORQUE_LIMITS`).
5. Head camera `head_camera` (fovy {fovy} deg), its view {eye_tilt:g} deg below the head's
   forward axis (the eyes held tilted down: `EYE_TILT_DEG`); elliptic friction cone
   (impratio {impratio:g}), contact solref {solref}, solimp {solimp}; no shadows.

### Contacts and forces

With the authors' settings (pyramidal cone, friction 3.5, MuJoCo's default solref/solimp, unbounded
servos), fingertips sank 9-11 mm into the objects and a scripted grasp pressed the mustard bottle
with 120-165 N, since the closing position servos and the arm pushed without bound. The elliptic
cone and the stiffer solref/solimp keep fingertips within about 1 mm of the surface (0.4-1.4 mm at
most over 50 scripted grasps of each paper object); the motor bounds keep the hand's full-close
squeeze of a paper object under 50 N (the arm driving the thumb onto the flat pudding box or the
power drill adds to it: up to 97 N and 137 N) while the scripted grasp still lifts the 1.13 kg
bleach bottle. The bounds are
derived, not read from a datasheet (the URDF's efforts are 50000 placeholders): see `MOTOR_TORQUE`
in `icub_grasp_env/robot/hand.py` and `ARM_TORQUE_LIMITS` in `icub_grasp_env/robot/spec_tables.py`.
Measured figures: `python benchmarks/grasp_physics.py`.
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
        capsules=", ".join(f"`{name}`" for name in COLLISION_BODIES),
        quantile=CAPSULE_QUANTILE,
        palm_mass=PALM_MASS,
        motor_torque=MOTOR_TORQUE,
        n_act=len(ICUB.arm_joints + NECK_JOINTS),
        armature=ARMATURE_PER_KP,
        fovy=HEAD_CAMERA_FOVY,
        eye_tilt=EYE_TILT_DEG,
        impratio=IMPRATIO,
        solref=CONTACT_SOLREF,
        solimp=CONTACT_SOLIMP,
    )
    readme.write_text(readme.read_text().replace("robot.xml", "body.xml") + steps)
    return robot_xml
