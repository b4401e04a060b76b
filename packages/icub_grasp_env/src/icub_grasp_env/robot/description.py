"""The robot as the task reads it, described once: hand motors, fingertips, frames, postures.

The action and observation sizes, the reward's finger count, the scene's ids, the hand builder,
the reset, the planners and the scripted demonstrations read `ICUB`; a variant made with
`dataclasses.replace` (another motor, another fingertip) gives other action and observation
spaces with no other edit. The numbers behind it are the tables of `spec_tables`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from icub_grasp_env.robot.spec_tables import (
    ARM_JOINTS,
    FINGERTIPS,
    HAND_MOTORS,
    INITIAL_HAND_MOTORS,
    INITIAL_POSTURE,
    HandMotor,
)


@dataclass(frozen=True)
class RobotDescription:
    """A hand on an arm, as the env's parts read it (names as in ARCHITECTURE.md "Robot model")."""

    motors: tuple[HandMotor, ...]
    """Hand motors (tendon and actuator names), in the order of the action and of `joints`."""
    fingertips: tuple[str, ...]
    """Fingers in the order of `touch`; each has the geom `tip_geom(finger)`."""
    spread_motors: tuple[str, ...]
    """Motors that spread or oppose the fingers instead of closing them."""
    end_effector: str
    """The site the cartesian action, IK and grasp poses move (the hand frame)."""
    hand_link: str
    """The body the articulated hand is built on."""
    arm_joints: tuple[str, ...]
    """The joints the cartesian IK moves, each with a position actuator of its name."""
    gaze_joints: tuple[str, ...]
    """The neck joints (pitch, yaw) that aim the head camera."""
    head_camera: str
    initial_posture: Mapping[str, float]
    """Joint name -> initial angle (rad) for every articulated joint."""
    initial_motors: Mapping[str, float]
    """Hand motor name -> initial target."""
    ik_starts: tuple[Mapping[str, float], ...]
    """Postures the reset's IK starts from, in turn: the initial one with these joints moved."""
    parked_arm: Mapping[str, float]
    """Where the arm waits while the object is put down and seen (joint name -> angle)."""
    open_hand_points: tuple[tuple[float, float, float], ...]
    """Points of the open hand in the end-effector frame (m): none may enter the object."""

    @property
    def motor_names(self) -> tuple[str, ...]:
        """The motors' names, in action order."""
        return tuple(motor.name for motor in self.motors)


def tip_geom(finger: str) -> str:
    """The name of a finger's fingertip collision geom."""
    return f"{finger}_tip_collision"


ICUB = RobotDescription(
    motors=HAND_MOTORS,
    fingertips=FINGERTIPS,
    spread_motors=("r_hand_finger", "r_thumb_oppose"),  # abduction, thumb opposition
    end_effector="r_hand_dh_frame",
    hand_link="r_hand",
    arm_joints=ARM_JOINTS,
    gaze_joints=("neck_pitch", "neck_yaw"),
    head_camera="head_camera",
    initial_posture=INITIAL_POSTURE,
    initial_motors=INITIAL_HAND_MOTORS,
    # From the initial posture alone, IK stops in a local minimum short of some reachable
    # targets; each of these starts reached some of them (found by trying single-joint moves
    # over seeded resets).
    ik_starts=({}, {"r_shoulder_yaw": 1.1}, {"r_elbow": 1.6}, {"r_wrist_prosup": 0.75}),
    # hanging beside the body, clear of the table, the placement area and the head camera's view
    parked_arm={
        "torso_pitch": 0.0,
        "r_shoulder_pitch": 0.0,
        "r_shoulder_roll": 0.4,
        "r_elbow": 0.3,
    },
    open_hand_points=(
        (0.0, 0.0, 0.0),  # palm centre (r_hand_dh_frame)
        (-0.05, -0.033, 0.009),  # palm front corners
        (-0.05, 0.033, 0.009),
        (0.03, -0.033, 0.009),
        (0.03, 0.033, 0.009),
        (0.09, -0.022, 0.0),  # index and little fingertips, fingers open
        (0.078, 0.022, 0.0),
        (-0.015, -0.03, 0.04),  # the opposed thumb, middle and tip
        (-0.014, -0.03, 0.082),
    ),
)
"""The iCub v2.5 with its right hand (docs/task.md section 1)."""
