"""The robot and scene tables of docs/task.md sections 1-2 as data: hand, arm, postures, table."""

from __future__ import annotations

from dataclasses import dataclass

FINGERTIPS: tuple[str, ...] = ("thumb", "index", "middle", "ring", "little")
"""Finger names in the order of the touch observation."""

FINGERTIP_OFFSET = 0.0168
"""Distance (m) from the last joint of a finger to its fingertip."""

FINGERTIP_FRICTION = 3.5
FINGERTIP_CONDIM = 4
PHALANX_FRICTION = 1.0


@dataclass(frozen=True)
class HandJoint:
    """One hinge of the articulated hand: about its local z axis, next joint `offset` m along x."""

    name: str
    finger: str
    lower: float
    upper: float
    offset: float

    @property
    def locked(self) -> bool:
        """True for a joint the real hand does not move (middle_0)."""
        return self.lower == self.upper


MOTOR_ACTION_STEP = 0.2
"""Increment (rad) of a hand motor's target per unit of action (docs/task.md section 4)."""


@dataclass(frozen=True)
class HandMotor:
    """One of the 9 hand motors: a position actuator on a tendon sum_i coef_i * q_i, its target
    moved by `action_step` per unit of action."""

    name: str
    lower: float
    upper: float
    coupling: tuple[tuple[str, float], ...]
    kp: float
    action_step: float = MOTOR_ACTION_STEP


_FLEX = (0.0, 1.5708)


def _finger(name: str, first: tuple[float, float], offsets: tuple[float, float, float]):
    """The 4 joints of one finger: joint 0 with its own range, then 3 flexion joints."""
    ranges = (first, _FLEX, _FLEX, _FLEX)
    lengths = (*offsets, FINGERTIP_OFFSET)
    return tuple(
        HandJoint(f"{name}_{i}", name, lo, hi, length)
        for i, ((lo, hi), length) in enumerate(zip(ranges, lengths, strict=True))
    )


HAND_JOINTS: tuple[HandJoint, ...] = (
    *_finger("thumb", (0.0, 1.5708), (0.0211, 0.026, 0.022)),
    *_finger("index", (0.0, 0.349), (0.0148, 0.0259, 0.022)),
    *_finger("middle", (0.0, 0.0), (0.0153, 0.0258, 0.024)),
    *_finger("ring", (-0.349, 0.0), (0.0148, 0.0259, 0.022)),
    *_finger("little", (-0.349, 0.0), (0.0148, 0.0219, 0.019)),
)
"""The 20 hand hinges, docs/task.md section 1 (middle_0 locked at 0)."""

_PINKY = tuple((f"{f}_{i}", 0.5) for f in ("ring", "little") for i in (1, 2, 3))

HAND_MOTORS: tuple[HandMotor, ...] = (
    HandMotor(
        "r_hand_finger", 0.0, 1.047, (("index_0", 1.0), ("ring_0", -1.0), ("little_0", -1.0)), 20.0
    ),
    HandMotor("r_thumb_oppose", 0.0, 1.5708, (("thumb_0", 1.0),), 20.0),
    HandMotor("r_thumb_proximal", 0.0, 1.5708, (("thumb_1", 1.0),), 20.0),
    HandMotor("r_thumb_distal", 0.0, 2.966, (("thumb_2", 1.0), ("thumb_3", 1.0)), 20.0),
    HandMotor("r_index_proximal", 0.0, 1.5708, (("index_1", 1.0),), 20.0),
    HandMotor("r_index_distal", 0.0, 2.966, (("index_2", 1.0), ("index_3", 1.0)), 20.0),
    HandMotor("r_middle_proximal", 0.0, 1.5708, (("middle_1", 1.0),), 20.0),
    HandMotor("r_middle_distal", 0.0, 2.966, (("middle_2", 1.0), ("middle_3", 1.0)), 20.0),
    HandMotor("r_pinky", 0.0, 4.36, _PINKY, 25.0, action_step=0.4),  # ring + little: twice
)
"""The 9 hand motors with ctrl ranges (rad), couplings and action steps, docs/task.md sections 1
and 4."""

TORSO_JOINTS: tuple[str, ...] = ("torso_pitch", "torso_roll", "torso_yaw")
RIGHT_ARM_JOINTS: tuple[str, ...] = (
    "r_shoulder_pitch",
    "r_shoulder_roll",
    "r_shoulder_yaw",
    "r_elbow",
    "r_wrist_prosup",
    "r_wrist_pitch",
    "r_wrist_yaw",
)
ARM_JOINTS: tuple[str, ...] = TORSO_JOINTS + RIGHT_ARM_JOINTS
"""Torso + right arm joints: the joints the cartesian IK moves."""

NECK_JOINTS: tuple[str, ...] = ("neck_pitch", "neck_roll", "neck_yaw")
"""Neck joints, articulated for gaze."""

BODY_JOINT_KP: dict[str, float] = {
    "torso_pitch": 990.0,
    "torso_roll": 990.0,
    "torso_yaw": 990.0,
    "r_shoulder_pitch": 600.0,
    "r_shoulder_roll": 600.0,
    "r_shoulder_yaw": 400.0,
    "r_elbow": 400.0,
    "r_wrist_prosup": 200.0,
    "r_wrist_pitch": 200.0,
    "r_wrist_yaw": 200.0,
    "neck_pitch": 100.0,
    "neck_roll": 100.0,
    "neck_yaw": 100.0,
}
"""Position-actuator gains (N m / rad) of the torso, arm and neck (the authors' kp 100..990)."""

ARM_TORQUE_LIMITS: dict[str, float] = {
    "torso_pitch": 10.0,
    "torso_roll": 10.0,
    "torso_yaw": 10.0,
    "r_shoulder_pitch": 8.0,
    "r_shoulder_roll": 8.0,
    "r_shoulder_yaw": 5.0,
    "r_elbow": 5.0,
    "r_wrist_prosup": 2.0,
    "r_wrist_pitch": 2.0,
    "r_wrist_yaw": 2.0,
}
"""Force bounds (N m) of the torso and arm servos, so the palm or forearm driven into the table
or an object pushes with tens of newtons, not the hundreds a kp of 200..990 gives. Derived (the
URDF's effort 50000 is a placeholder): gravity is compensated, so each bound is about twice
the torque that lifts the 1.13 kg bleach bottle at that joint's lever arm in the grasping postures
(estimated: wrist ~8 cm, elbow ~25 cm, shoulder ~35 cm, torso ~45 cm from the held object)."""

INITIAL_HAND_MOTORS: dict[str, float] = {
    "r_hand_finger": 0.01,
    "r_thumb_oppose": 1.5708,
    "r_thumb_proximal": 0.01,
    "r_thumb_distal": 0.01,
    "r_index_proximal": 0.01,
    "r_index_distal": 0.01,
    "r_middle_proximal": 0.01,
    "r_middle_distal": 0.01,
    "r_pinky": 0.3,
}
"""Initial hand motor targets: fingers open (0.01), thumb opposed (1.5708), pinky 0.3."""

INITIAL_BODY_POSTURE: dict[str, float] = {
    "torso_pitch": 0.279,
    "torso_roll": 0.0,
    "torso_yaw": 0.015,
    "r_shoulder_pitch": -0.556,
    "r_shoulder_roll": 1.057,
    "r_shoulder_yaw": -0.127,
    "r_elbow": 0.909,
    "r_wrist_prosup": 0.113,
    "r_wrist_pitch": 0.43,
    "r_wrist_yaw": -0.299,
    "neck_pitch": -0.69,
    "neck_roll": 0.0,
    "neck_yaw": -0.374,
}
"""Torso, arm and neck posture (solved by IK on the converted model): torso leaning forward,
r_hand_dh_frame at (-0.30, 0.30, 1.08), 13 cm above the table beside OBJECT_AREA (so it does not
hide the area from the head camera), palm facing down and towards the area (z axis about
(0, -0.7, -0.7)), head camera looking at the area's centre."""


def hand_joint_split(motor: HandMotor, value: float) -> dict[str, float]:
    """Joint angles of a motor's tendon at length `value` when its joints share it equally."""
    n = len(motor.coupling)
    return {joint: value / (n * coef) for joint, coef in motor.coupling}


INITIAL_POSTURE: dict[str, float] = {
    **INITIAL_BODY_POSTURE,
    "middle_0": 0.0,
    **{
        joint: q
        for motor in HAND_MOTORS
        for joint, q in hand_joint_split(motor, INITIAL_HAND_MOTORS[motor.name]).items()
    },
}
"""Joint name -> initial angle (rad) for every articulated joint of the robot."""

OBJECT_AREA: dict[str, tuple[float, float]] = {"x": (-0.40, -0.30), "y": (0.05, 0.25)}
"""World x and y bands (m) where objects are placed: 10 x 20 cm on the table (front edge at
x = -0.18), in front of the right shoulder (y = 0.12), within the right hand's comfortable reach."""

INITIAL_HAND_HEIGHT = 0.13
"""Height (m) of r_hand_dh_frame above the table top in the initial posture."""

TABLE_TOP_Z = 0.95
TABLE_POS: tuple[float, float, float] = (-0.68, 0.0, 0.9)
TABLE_HALF_SIZE: tuple[float, float, float] = (0.5, 1.0, 0.05)
ROBOT_ROOT_Z = 1.0
HEAD_CAMERA_FOVY = 42.46
