"""Gaze control: neck pitch and yaw putting a world point at the head camera's image centre."""

from __future__ import annotations

import mujoco
import numpy as np

GAZE_ITERS = 8
FD_STEP = 1e-4  # rad, finite-difference step of the gaze Jacobian
GAZE_TOL = 1e-4  # normalised image coordinates


def _image_offset(data: mujoco.MjData, camera_id: int, target: np.ndarray) -> np.ndarray:
    """Normalised image coordinates (x/depth, y/depth) of the target; zero at the image centre."""
    local = data.cam_xmat[camera_id].reshape(3, 3).T @ (target - data.cam_xpos[camera_id])
    depth = max(-local[2], 1e-6)  # MuJoCo cameras look along -z
    return local[:2] / depth


def look_at(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    camera_id: int,
    neck_qpos: np.ndarray,
    neck_range: np.ndarray,
    target: np.ndarray,
) -> np.ndarray:
    """Set the neck joints (pitch, yaw addresses in `neck_qpos`) so the camera looks at `target`.

    Gauss-Newton on a finite-difference Jacobian, clamped to the joint ranges; returns the joint
    values (also left in `data.qpos`, with the kinematics updated).
    """
    q = data.qpos[neck_qpos].copy()
    jac = np.empty((2, len(q)))
    for _ in range(GAZE_ITERS):
        data.qpos[neck_qpos] = q
        mujoco.mj_kinematics(model, data)
        error = _image_offset(data, camera_id, target)
        if np.max(np.abs(error)) < GAZE_TOL:
            break
        for i in range(len(q)):
            data.qpos[neck_qpos[i]] = q[i] + FD_STEP
            mujoco.mj_kinematics(model, data)
            jac[:, i] = (_image_offset(data, camera_id, target) - error) / FD_STEP
            data.qpos[neck_qpos[i]] = q[i]
        q = np.clip(
            q - np.linalg.lstsq(jac, error, rcond=None)[0], neck_range[:, 0], neck_range[:, 1]
        )
    data.qpos[neck_qpos] = q
    mujoco.mj_kinematics(model, data)
    return q
