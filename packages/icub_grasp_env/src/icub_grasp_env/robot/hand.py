"""The articulated iCub v2.5 right hand, built with MjSpec (tables: docs/task.md section 1).

Frames. Every pose below is given in the end-effector frame `r_hand_dh_frame` (x from the wrist
towards the fingertips, z the palm normal pointing out of the palm, thumb on the -y side); the
caller says where that frame sits in its palm body. Each finger is a chain of bodies whose hinges
turn about their local z axis, the next joint `offset` metres along local x (`HAND_JOINTS`): joint 0
(abduction, opposition) turns about the palm normal or the finger direction, the frame then turns
-90 deg about x so that the flexion joints curl the finger towards +z of the palm.

Couplings. Each motor is a position actuator on a fixed tendon sum_i c_i q_i with the coefficients
of `HAND_MOTORS`. Joints of a multi-joint tendon carry a passive stiffness that splits the tendon's
motion equally among them while they move freely; when a proximal phalanx is blocked by an object
the distal ones keep closing, so the fingers wrap around it. The actuator gain is raised by the
tendon's stiffness so that an unloaded finger reaches its target exactly (see `_gain`).

Forces. Each motor's tendon force is bounded by MOTOR_TORQUE (model README, "Contacts and
forces"), so a closed hand squeezes with about a newton per finger, not with the hundreds of
newtons an unbounded position servo pushes. The thumb's geoms collide with the other fingers
(THUMB_BIT), so it cannot pass through them.
"""

from __future__ import annotations

import mujoco
import numpy as np

from icub_grasp_env.robot.physics import (
    HAND_CONAFFINITY,
    HAND_CONTYPE,
    THUMB_BIT,
    apply_physics_options,
    set_contact_params,
)
from icub_grasp_env.robot.spec_tables import (
    FINGERTIP_CONDIM,
    FINGERTIP_FRICTION,
    FINGERTIPS,
    HAND_JOINTS,
    HAND_MOTORS,
    PHALANX_FRICTION,
    HandMotor,
)

PALM_BOX_POS = (-0.01, 0.0, -0.0135)
PALM_BOX_HALF = (0.04, 0.033, 0.0215)
"""Palm box in the dh frame: back of the hand at z = -0.035, palm surface at z = +0.008."""

PHALANX_RADIUS = 0.0065
FINGER_RGBA = (0.85, 0.85, 0.85, 1.0)
TIP_RGBA = (0.35, 0.35, 0.4, 1.0)
TOUCH_MARGIN = 0.002
"""The touch site is the tip capsule grown by this much, so it encloses all the tip's contacts."""

COUPLED_STIFFNESS = 0.01
"""Passive stiffness (N m / rad) of joints that share a tendon: it splits the tendon's motion
equally, and is small beside MOTOR_TORQUE. The authors' 2 to 3 would take all of a bounded
motor's force within 0.025 rad; the hand is gravity-compensated, so nothing else needs it."""

MOTOR_TORQUE = 0.05
"""Bound (N m per unit of tendon length) of each hand motor's force: about 0.8 N at a fingertip
6.5 cm from the proximal joint. Derived, not from a datasheet: the largest of the values tried
(0.3, 0.15, 0.1, 0.07, 0.05) at which a full-close squeeze of the seven paper objects stayed under
50 N on the seeds first measured (0.07 gave 62 N on the pudding box, 56 N on the bleach bottle),
while the scripted grasp still lifts the 1.13 kg bleach bottle. The arm adds to it where it drives
the opposed thumb onto an object too flat to pinch: peak hand-object forces of 97 N (pudding box)
and 137 N (power drill) over the 50 scripted grasps of seeds 1000-1049 (grasp_physics.py)."""

PALM_MASS = 0.248
"""Mass (kg) of the r_hand body (the URDF's), given the palm box's inertia (the URDF's is a
0.01 kg m^2 placeholder per axis)."""

JOINT_DAMPING = 0.02
JOINT_ARMATURE = 0.0005
"""Per hand joint (N m s / rad, kg m^2): light enough that a bounded motor closes an unloaded
finger in about a second (with 0.1 and 0.002 a motor had moved 0.49 of its 1.57 rad after 1 s)."""
LOCKED_RANGE = 1e-6
"""MuJoCo needs lower < upper: a locked joint (middle_0) gets the range [0, LOCKED_RANGE]."""

_FINGER_FRAME = (0.0, 1.0, 0.0, 0.0)
"""Finger base orientation in the dh frame (pi about x): x along the fingers, z = -palm normal."""

_THUMB_FRAME = (0.5, 0.5, -0.5, -0.5)
"""Thumb base orientation in the dh frame: x = -y (out of the hand side), z = -x (opposition)."""

FINGER_BASES: dict[str, tuple[tuple[float, float, float], tuple[float, float, float, float]]] = {
    "thumb": ((-0.015, -0.030, 0.002), _THUMB_FRAME),
    "index": ((0.016, -0.0215, -0.004), _FINGER_FRAME),
    "middle": ((0.016, -0.007, -0.004), _FINGER_FRAME),
    "ring": ((0.016, 0.0075, -0.004), _FINGER_FRAME),
    "little": ((0.012, 0.022, -0.004), _FINGER_FRAME),
}
"""Pose (position, wxyz quaternion) of each finger's joint 0 in the dh frame."""

_FLEXION_TURN = (np.sqrt(0.5), -np.sqrt(0.5), 0.0, 0.0)
"""-90 deg about x between joint 0 and the flexion joints (the DH alpha of the iCub fingers)."""


def _compose(
    pos: np.ndarray, quat: np.ndarray, local_pos, local_quat
) -> tuple[np.ndarray, np.ndarray]:
    """Pose of a child given in frame (pos, quat): (pos + R local_pos, quat * local_quat)."""
    out_pos = np.zeros(3)
    out_quat = np.zeros(4)
    mujoco.mju_rotVecQuat(out_pos, np.asarray(local_pos, float), np.asarray(quat, float))
    mujoco.mju_mulQuat(out_quat, np.asarray(quat, float), np.asarray(local_quat, float))
    return np.asarray(pos, float) + out_pos, out_quat


def _coupled_joints() -> set[str]:
    """Joints driven by a tendon over several joints: they get the splitting stiffness."""
    return {j for m in HAND_MOTORS if len(m.coupling) > 1 for j, _ in m.coupling}


def _gain(motor: HandMotor) -> float:
    """kp + k / sum(c_i^2): cancels the passive stiffness' steady error of an unloaded tendon."""
    if len(motor.coupling) == 1:
        return motor.kp
    return motor.kp + COUPLED_STIFFNESS / sum(c * c for _, c in motor.coupling)


def _contact_bits(finger: str) -> tuple[int, int]:
    """contype, conaffinity of a phalanx: the thumb's touch the fingers', no finger the others'."""
    if finger == "thumb":
        return HAND_CONTYPE | THUMB_BIT, HAND_CONAFFINITY
    return HAND_CONTYPE, HAND_CONAFFINITY | THUMB_BIT


def _add_phalanx_geom(
    body: mujoco.MjsBody, finger: str, name: str, length: float, tip: bool
) -> None:
    """Capsule along local x from the joint to the next joint (or the fingertip)."""
    end = length - PHALANX_RADIUS if tip else length
    contype, conaffinity = _contact_bits(finger)
    geom = body.add_geom(
        name=name,
        type=mujoco.mjtGeom.mjGEOM_CAPSULE,
        fromto=[0, 0, 0, max(end, 1e-4), 0, 0],
        size=[PHALANX_RADIUS, 0, 0],
        friction=[FINGERTIP_FRICTION if tip else PHALANX_FRICTION, 0.005, 0.0001],
        condim=FINGERTIP_CONDIM if tip else 3,
        contype=contype,
        conaffinity=conaffinity,
        rgba=TIP_RGBA if tip else FINGER_RGBA,
        density=1000.0,
        group=2,
    )
    set_contact_params(geom)


def _add_finger(
    parent: mujoco.MjsBody, finger: str, pos, quat, coupled: set[str], angle_unit: float
) -> None:
    """One finger: 4 nested bodies with hinges about local z, tip geom, touch site.

    `angle_unit` converts radians to the spec's angle unit (the compiler's degree flag).
    """
    joints = [j for j in HAND_JOINTS if j.finger == finger]
    body = parent
    local_pos, local_quat = np.asarray(pos, float), np.asarray(quat, float)
    for k, joint in enumerate(joints):
        body = body.add_body(name=joint.name, pos=local_pos, quat=local_quat, gravcomp=1.0)
        upper = joint.lower + LOCKED_RANGE if joint.locked else joint.upper
        body.add_joint(
            name=joint.name,
            type=mujoco.mjtJoint.mjJNT_HINGE,
            axis=[0, 0, 1],
            range=[joint.lower * angle_unit, upper * angle_unit],
            limited=mujoco.mjtLimited.mjLIMITED_TRUE,
            stiffness=COUPLED_STIFFNESS if joint.name in coupled else 0.0,
            damping=JOINT_DAMPING,
            armature=JOINT_ARMATURE,
        )
        tip = k == len(joints) - 1
        if k > 0:  # joint 0 sits inside the palm (abduction / opposition axis)
            geom_name = f"{finger}_tip_collision" if tip else f"{joint.name}_collision"
            _add_phalanx_geom(body, finger, geom_name, joint.offset, tip)
        else:
            body.add_geom(
                type=mujoco.mjtGeom.mjGEOM_SPHERE,
                size=[0.004, 0, 0],
                contype=0,
                conaffinity=0,
                group=3,
                density=1000.0,
            )
        local_pos = np.array([joint.offset, 0.0, 0.0])
        local_quat = np.asarray(_FLEXION_TURN) if k == 0 else np.array([1.0, 0, 0, 0])
    half = (joints[-1].offset - PHALANX_RADIUS) / 2
    body.add_site(
        name=f"{finger}_touch",
        type=mujoco.mjtGeom.mjGEOM_CAPSULE,
        pos=[half, 0, 0],
        quat=[np.sqrt(0.5), 0, np.sqrt(0.5), 0],  # capsule axis z -> x
        size=[PHALANX_RADIUS + TOUCH_MARGIN, half, 0],
        group=4,
    )


def _set_palm_inertia(palm: mujoco.MjsBody, box_pos: np.ndarray, box_quat: np.ndarray) -> None:
    """PALM_MASS as a solid palm box at its centre and axes: inertia m (b^2 + c^2) / 3 and so on."""
    a, b, c = PALM_BOX_HALF
    palm.explicitinertial = True
    palm.mass = PALM_MASS
    palm.ipos = list(box_pos)
    palm.iquat = list(box_quat)
    palm.fullinertia = [float("nan")] * 6  # unset: the diagonal below is the inertia
    palm.inertia = [PALM_MASS * (y * y + z * z) / 3.0 for y, z in ((b, c), (a, c), (a, b))]


def add_hand(spec: mujoco.MjSpec, palm: mujoco.MjsBody, dh_pos, dh_quat) -> None:
    """Add palm geometry, 5 fingers, 9 coupled motors and 5 touch sensors to body `palm`.

    `dh_pos`, `dh_quat` give the pose of the `r_hand_dh_frame` in `palm`'s frame.
    """
    pos, quat = _compose(dh_pos, dh_quat, PALM_BOX_POS, (1, 0, 0, 0))
    _set_palm_inertia(palm, pos, quat)
    geom = palm.add_geom(
        name=f"{palm.name}_collision_0",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        pos=pos,
        quat=quat,
        size=list(PALM_BOX_HALF),
        friction=[PHALANX_FRICTION, 0.005, 0.0001],
        contype=HAND_CONTYPE,
        conaffinity=HAND_CONAFFINITY,
        rgba=FINGER_RGBA,
        group=2,
        mass=0.0,
    )
    set_contact_params(geom)
    coupled = _coupled_joints()
    angle_unit = np.degrees(1.0) if spec.compiler.degree else 1.0
    for finger in FINGERTIPS:
        base_pos, base_quat = FINGER_BASES[finger]
        pos, quat = _compose(dh_pos, dh_quat, base_pos, base_quat)
        _add_finger(palm, finger, pos, quat, coupled, angle_unit)
    for motor in HAND_MOTORS:
        tendon = spec.add_tendon(name=motor.name)
        for joint, coef in motor.coupling:
            tendon.wrap_joint(joint, coef)
        act = spec.add_actuator(
            name=motor.name,
            trntype=mujoco.mjtTrn.mjTRN_TENDON,
            target=motor.name,
            ctrlrange=[motor.lower, motor.upper],
            ctrllimited=mujoco.mjtLimited.mjLIMITED_TRUE,
        )
        act.set_to_position(kp=motor.kp)
        act.gainprm[0] = _gain(motor)
        act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.forcerange = [-MOTOR_TORQUE, MOTOR_TORQUE]
    for finger in FINGERTIPS:
        spec.add_sensor(
            name=f"{finger}_touch",
            type=mujoco.mjtSensor.mjSENS_TOUCH,
            objtype=mujoco.mjtObj.mjOBJ_SITE,
            objname=f"{finger}_touch",
        )


def hand_spec() -> mujoco.MjSpec:
    """The hand alone on a fixed palm (dh frame = world, palm facing up) with the task's physics."""
    spec = mujoco.MjSpec()
    spec.modelname = "icub_right_hand"
    spec.compiler.degree = False
    apply_physics_options(spec)
    palm = spec.worldbody.add_body(name="r_hand", pos=[0, 0, 0.2])
    palm.add_site(name="r_hand_dh_frame")  # add_hand gives the palm its mass and inertia
    add_hand(spec, palm, (0, 0, 0), (1, 0, 0, 0))
    spec.worldbody.add_light(pos=[0, 0, 1.5], dir=[0, 0, -1])
    return spec
