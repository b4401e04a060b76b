"""Observation spaces of ICubGrasp-v0 (docs/task.md section 4), the pixel mode's frame history."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from gymnasium import spaces

from icub_grasp_env.robot.description import RobotDescription

OBS_MODES = ("state", "pixels")
NUM_FRAMES = 3  # pixels holds the frames t, t-1, t-2, most recent first


def _unbounded(size: int) -> spaces.Box:
    return spaces.Box(-np.inf, np.inf, shape=(size,), dtype=np.float64)


def observation_space(
    robot: RobotDescription,
    obs_mode: str,
    privileged: bool,
    image_size: tuple[int, int],
    hand_frame: bool = False,
    elapsed: bool = False,
) -> spaces.Dict:
    """The Dict space: cartesian, joints (one per motor of `robot`), touch (one per fingertip),
    superquadric_center (+ center_in_hand and hand_rotation, + elapsed, + pixels, +
    object_pose)."""
    keys: dict[str, spaces.Space] = {
        "cartesian": _unbounded(6),
        "joints": _unbounded(len(robot.motors)),
        "touch": spaces.Box(0.0, 1.0, shape=(len(robot.fingertips),), dtype=np.float64),
        "superquadric_center": _unbounded(3),
    }
    if hand_frame:
        keys["center_in_hand"] = _unbounded(3)
        keys["hand_rotation"] = spaces.Box(-1.0, 1.0, shape=(9,), dtype=np.float64)
    if elapsed:
        keys["elapsed"] = spaces.Box(0.0, np.inf, shape=(1,), dtype=np.float64)
    if obs_mode == "pixels":
        keys["pixels"] = spaces.Box(0, 255, shape=(NUM_FRAMES, *image_size, 3), dtype=np.uint8)
    if privileged:
        keys["object_pose"] = _unbounded(7)
    return spaces.Dict(keys)


class FrameHistory:
    """The last NUM_FRAMES camera frames, most recent first; a reset fills each slot with one."""

    def __init__(self, image_size: tuple[int, int]):
        self.frames = np.zeros((NUM_FRAMES, *image_size, 3), dtype=np.uint8)

    def reset(self, frame: np.ndarray) -> None:
        """Start an episode: every slot holds the first frame."""
        self.frames[:] = frame

    def push(self, frame: np.ndarray) -> None:
        """Shift the history one step and put the new frame first."""
        self.frames[1:] = self.frames[:-1].copy()
        self.frames[0] = frame


def center_in_hand(
    center: Sequence[float], hand_pos: Sequence[float], hand_mat: Sequence[float]
) -> np.ndarray:
    """A world point in the hand frame (m): R^T (center - hand_pos), R the hand's rotation
    (row-major 9); plain float arithmetic on the lists the env reads every step."""
    (cx, cy, cz), (hx, hy, hz) = center, hand_pos
    dx, dy, dz = cx - hx, cy - hy, cz - hz
    r = hand_mat
    return np.array(
        [
            r[0] * dx + r[3] * dy + r[6] * dz,
            r[1] * dx + r[4] * dy + r[7] * dz,
            r[2] * dx + r[5] * dy + r[8] * dz,
        ]
    )
