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

Default classes. As in the MuJoCo Menagerie models, the shared settings sit in default classes
(`_add_classes`): `hand` (joints, palm and phalanx contacts, touch sites, motors), under it
`finger` and `thumb` (their phalanges' contact bits), under each its `_tip` class (fingertip
friction); `hand_marker` for the non-colliding spheres at joint 0. The elements carry only what
is their own (names, poses, sizes, ranges, gains).
"""

from __future__ import annotations

import mujoco
import numpy as np

from icub_grasp_env.robot.description import ICUB, tip_geom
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
    HAND_JOINTS,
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

HAND_CLASS, MARKER_CLASS = "hand", "hand_marker"
"""The hand's root default class and that of the non-colliding spheres (module docstring)."""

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
    return {j for m in ICUB.motors if len(m.coupling) > 1 for j, _ in m.coupling}


def _gain(motor: HandMotor) -> float:
    """kp + k / sum(c_i^2): cancels the passive stiffness' steady error of an unloaded tendon."""
    if len(motor.coupling) == 1:
        return motor.kp
    return motor.kp + COUPLED_STIFFNESS / sum(c * c for _, c in motor.coupling)


def _contact_bits(kind: str) -> tuple[int, int]:
    """contype, conaffinity of a phalanx: the thumb's touch the fingers', no finger the others'."""
    if kind == "thumb":
        return HAND_CONTYPE | THUMB_BIT, HAND_CONAFFINITY
    return HAND_CONTYPE, HAND_CONAFFINITY | THUMB_BIT


def _phalanx_class(spec: mujoco.MjSpec, finger: str, tip: bool) -> mujoco.MjsDefault:
    """The default class of a phalanx of `finger`: `thumb` or `finger`, `_tip` for the last."""
    kind = "thumb" if finger == "thumb" else "finger"
    return spec.find_default(f"{kind}_tip" if tip else kind)


def _add_classes(spec: mujoco.MjSpec) -> None:
    """Add the hand's default classes (module docstring) under the spec's main class."""
    hand = spec.add_default(HAND_CLASS, spec.default)
    hand.joint.limited = mujoco.mjtLimited.mjLIMITED_TRUE
    hand.joint.damping = [JOINT_DAMPING, 0.0, 0.0]  # a 3-vector, as add_joint(damping=) sets
    hand.joint.armature = JOINT_ARMATURE
    hand.geom.friction = [PHALANX_FRICTION, 0.005, 0.0001]
    hand.geom.contype, hand.geom.conaffinity = HAND_CONTYPE, HAND_CONAFFINITY
    hand.geom.rgba = list(FINGER_RGBA)
    hand.geom.group = 2
    set_contact_params(hand.geom)
    hand.site.type = mujoco.mjtGeom.mjGEOM_CAPSULE
    hand.site.group = 4
    hand.actuator.trntype = mujoco.mjtTrn.mjTRN_TENDON
    hand.actuator.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
    hand.actuator.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
    hand.actuator.forcerange = [-MOTOR_TORQUE, MOTOR_TORQUE]
    for kind in ("finger", "thumb"):
        phalanx = spec.add_default(kind, hand)
        phalanx.geom.type = mujoco.mjtGeom.mjGEOM_CAPSULE
        phalanx.geom.size = [PHALANX_RADIUS, 0, 0]
        phalanx.geom.contype, phalanx.geom.conaffinity = _contact_bits(kind)
        tip = spec.add_default(f"{kind}_tip", phalanx)
        tip.geom.friction = [FINGERTIP_FRICTION, 0.005, 0.0001]
        tip.geom.condim = FINGERTIP_CONDIM
        tip.geom.rgba = list(TIP_RGBA)
    marker = spec.add_default(MARKER_CLASS, spec.default)
    marker.geom.contype = marker.geom.conaffinity = 0
    marker.geom.group = 3


def _add_finger(
    spec: mujoco.MjSpec,
    parent: mujoco.MjsBody,
    finger: str,
    pos,
    quat,
    coupled: set[str],
    angle_unit: float,
) -> None:
    """One finger: 4 nested bodies with hinges about local z, capsule phalanges along local x
    from each joint to the next (the last to the fingertip), a touch site.

    `angle_unit` converts radians to the spec's angle unit (the compiler's degree flag).
    """
    hand, marker = spec.find_default(HAND_CLASS), spec.find_default(MARKER_CLASS)
    joints = [j for j in HAND_JOINTS if j.finger == finger]
    body = parent
    local_pos, local_quat = np.asarray(pos, float), np.asarray(quat, float)
    for k, joint in enumerate(joints):
        body = body.add_body(name=joint.name, pos=local_pos, quat=local_quat, gravcomp=1.0)
        upper = joint.lower + LOCKED_RANGE if joint.locked else joint.upper
        body.add_joint(
            hand,
            name=joint.name,
            range=[joint.lower * angle_unit, upper * angle_unit],
            stiffness=COUPLED_STIFFNESS if joint.name in coupled else 0.0,
        )
        tip = k == len(joints) - 1
        if k > 0:  # joint 0 sits inside the palm (abduction / opposition axis)
            end = joint.offset - PHALANX_RADIUS if tip else joint.offset
            body.add_geom(
                _phalanx_class(spec, finger, tip),
                name=tip_geom(finger) if tip else f"{joint.name}_collision",
                fromto=[0, 0, 0, max(end, 1e-4), 0, 0],
            )
        else:
            body.add_geom(marker, type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.004, 0, 0])
        local_pos = np.array([joint.offset, 0.0, 0.0])
        local_quat = np.asarray(_FLEXION_TURN) if k == 0 else np.array([1.0, 0, 0, 0])
    half = (joints[-1].offset - PHALANX_RADIUS) / 2
    body.add_site(
        hand,
        name=f"{finger}_touch",
        pos=[half, 0, 0],
        quat=[np.sqrt(0.5), 0, np.sqrt(0.5), 0],  # capsule axis z -> x
        size=[PHALANX_RADIUS + TOUCH_MARGIN, half, 0],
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
    """Add the hand's default classes, palm geometry, the fingers, the coupled motors and the
    fingertips' touch sensors (of the robot description) to body `palm`.

    `dh_pos`, `dh_quat` give the pose of the end-effector frame in `palm`'s frame.
    """
    _add_classes(spec)
    hand = spec.find_default(HAND_CLASS)
    pos, quat = _compose(dh_pos, dh_quat, PALM_BOX_POS, (1, 0, 0, 0))
    _set_palm_inertia(palm, pos, quat)
    palm.add_geom(
        hand,
        name=f"{palm.name}_collision_0",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        pos=pos,
        quat=quat,
        size=list(PALM_BOX_HALF),
        mass=0.0,
    )
    coupled = _coupled_joints()
    angle_unit = np.degrees(1.0) if spec.compiler.degree else 1.0
    for finger in ICUB.fingertips:
        base_pos, base_quat = FINGER_BASES[finger]
        pos, quat = _compose(dh_pos, dh_quat, base_pos, base_quat)
        _add_finger(spec, palm, finger, pos, quat, coupled, angle_unit)
    for motor in ICUB.motors:
        tendon = spec.add_tendon(name=motor.name)
        for joint, coef in motor.coupling:
            tendon.wrap_joint(joint, coef)
        act = spec.add_actuator(
            hand, name=motor.name, target=motor.name, ctrlrange=[motor.lower, motor.upper]
        )
        act.set_to_position(kp=motor.kp)
        act.gainprm[0] = _gain(motor)
    for finger in ICUB.fingertips:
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
    palm = spec.worldbody.add_body(name=ICUB.hand_link, pos=[0, 0, 0.2])
    palm.add_site(name=ICUB.end_effector)  # add_hand gives the palm its mass and inertia
    add_hand(spec, palm, (0, 0, 0), (1, 0, 0, 0))
    spec.worldbody.add_light(pos=[0, 0, 1.5], dir=[0, 0, -1])
    return spec
