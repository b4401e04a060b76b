"""Random object placement: a resting pose, uniform yaw, uniform x, y (docs/task.md section 2)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

CLEARANCE = 0.002  # m between the table and the object's lowest point when it is put down
RESTING_POSE_MODES = ("first", "any")
"""`first`: the library's first resting pose, the paper's "graspable configuration" (the object
standing as modelled where that is stable; the flat pudding box on a long narrow face, the drill on
its battery base: `graspable_up` of the YCB table); `any`: a uniform draw over the stable poses."""


def yaw_quat(yaw: float) -> np.ndarray:
    """The wxyz quaternion of a rotation by `yaw` about the world z axis."""
    return np.array([np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)])


@dataclass(frozen=True)
class Placement:
    """Uniform x and y bands (world, m), the table top height, and which resting poses to use."""

    x_range: tuple[float, float]
    y_range: tuple[float, float]
    table_height: float
    resting_pose: str = "first"

    def sample(
        self,
        rng: np.random.Generator,
        resting_poses: Sequence[np.ndarray],
        resting_heights: Sequence[float],
    ) -> np.ndarray:
        """Free-joint qpos (7): a resting pose turned by a uniform yaw, on the table."""
        pose = 0 if self.resting_pose == "first" else int(rng.integers(len(resting_poses)))
        quat = np.empty(4)
        mujoco.mju_mulQuat(quat, yaw_quat(rng.uniform(0.0, 2.0 * np.pi)), resting_poses[pose])
        x, y = rng.uniform(*self.x_range), rng.uniform(*self.y_range)
        z = self.table_height + resting_heights[pose] + CLEARANCE
        return np.concatenate([[x, y, z], quat])
