"""The reward of ICubGrasp-v0 (docs/task.md section 5) as pure functions of the task state."""

from __future__ import annotations

import math

import mujoco
import numpy as np

from icub_grasp_env.robot.description import ICUB

LIFT_REWARD_SCALE = 1000.0  # per metre of object height change in one step
ALIGNMENT_REWARD_SCALE = (
    100.0  # per metre of decrease of the centre's distance to the approach axis
)
MIN_FINGERS = 2  # fingertips in contact before the lift term may be positive
NUM_FINGERS = len(ICUB.fingertips)
SUCCESS_REWARD = 1.0  # added to the shaping terms on the success step
FAILURE_REWARD = -1.0  # the whole reward on a moved or fallen object and on the timeout step


def contact_reward(n_contacts: int, prev_n_contacts: int) -> float:
    """The change in the number of fingertips touching the object."""
    return float(n_contacts - prev_n_contacts)


def height_reward(height_change: float, n_contacts: int, touched_two: bool) -> float:
    """1000 x the height change: gains with >= 2 tips (x n/5) only, losses once 2 have touched."""
    reward = LIFT_REWARD_SCALE * height_change
    if reward > 0.0:
        return reward * n_contacts / NUM_FINGERS if n_contacts >= MIN_FINGERS else 0.0
    return reward if touched_two else 0.0


def approach_axis_distance(
    point: np.ndarray,
    frame_pos: np.ndarray,
    frame_xmat: np.ndarray,
    axis_point: np.ndarray | None = None,
) -> float:
    """Distance of a world point from the hand's approach line: the hand-frame z line through
    `axis_point` (the grasp's `GraspPose.axis_point`; the frame origin when None)."""
    offset, local = np.empty(3), np.empty(3)
    mujoco.mju_sub3(offset, point, frame_pos)
    mujoco.mju_mulMatTVec3(local, frame_xmat.reshape(9), offset)
    if axis_point is None:
        return math.hypot(local[0], local[1])
    return math.hypot(local[0] - axis_point[0], local[1] - axis_point[1])


def alignment_reward(prev_distance: float, distance: float, touched_two: bool) -> float:
    """100 x the decrease of the centre's distance to the approach axis, until 2 tips touched."""
    return 0.0 if touched_two else ALIGNMENT_REWARD_SCALE * (prev_distance - distance)


def step_reward(
    *,
    n_contacts: int,
    prev_n_contacts: int,
    height_change: float,
    touched_two: bool,
    axis_distance: float,
    prev_axis_distance: float,
    termination: str | None,
    truncated: bool,
) -> float:
    """The step reward: -1 on a moved or fallen object or timeout, else shaping (+1 on success)."""
    if termination in ("object_moved", "object_fell") or (truncated and termination is None):
        return FAILURE_REWARD
    reward = (
        contact_reward(n_contacts, prev_n_contacts)
        + height_reward(height_change, n_contacts, touched_two)
        + alignment_reward(prev_axis_distance, axis_distance, touched_two)
    )
    if termination == "success":
        reward += SUCCESS_REWARD
    return reward
