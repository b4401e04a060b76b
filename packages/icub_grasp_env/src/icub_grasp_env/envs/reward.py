"""The reward of ICubGrasp-v0 (docs/task.md section 5) as pure functions of the task state."""

from __future__ import annotations

import math
from collections.abc import Sequence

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
# Above any episode's return: the lift's 1000 x about 13 cm at most (success ends it at 10 cm),
# one per fingertip, the alignment's 100 x a start distance of some centimetres, the success's 1
MAX_RETURN = 150.0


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
    point: Sequence[float],
    frame_pos: Sequence[float],
    frame_xmat: np.ndarray | Sequence[float],
    axis_point: Sequence[float] | None = None,
) -> float:
    """Distance of a world point from the hand's approach line: the hand-frame z line through
    `axis_point` (the grasp's `GraspPose.axis_point`; the frame origin when None).

    Points are 3 numbers (arrays or lists), the rotation 3x3 or row-major 9; plain float
    arithmetic, since the env computes it every step (from lists it has read already).
    """
    r = frame_xmat.reshape(9).tolist() if isinstance(frame_xmat, np.ndarray) else frame_xmat
    (px, py, pz), (fx, fy, fz) = point, frame_pos
    dx, dy, dz = px - fx, py - fy, pz - fz
    local_x = r[0] * dx + r[3] * dy + r[6] * dz  # R^T (point - frame_pos)
    local_y = r[1] * dx + r[4] * dy + r[7] * dz
    if axis_point is None:
        return math.hypot(local_x, local_y)
    return math.hypot(local_x - axis_point[0], local_y - axis_point[1])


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
