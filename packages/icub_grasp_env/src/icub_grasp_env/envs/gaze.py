"""Gaze control: neck pitch and yaw putting a world point at the head camera's image centre.

Camera poses: MuJoCo computes `cam_xpos` and `cam_xmat` in `mj_camlight` (which `mj_forward` and
`mj_step` call), not in `mj_kinematics`; after moving the neck, `look_at` calls both.

The image Jacobian is analytic. A hinge joint with world axis a and anchor p turning by dq moves
the camera frame (rotation R, position c) rigidly, so a world target t, at l = R^T (t - c) in the
camera frame, moves there by dl = -R^T (a x (t - p)) dq. The gaze error is the pair of angles
u = atan2(l_x, d), v = atan2(l_y, d) (depth d = -l_z: MuJoCo cameras look along -z), zero at the
image centre and defined for a target behind the camera too; they change by
du = (d dl_x + l_x dl_z) / (l_x^2 + d^2) and dv = (d dl_y + l_y dl_z) / (l_y^2 + d^2). The
arithmetic is compiled (numba): `GazeTracker.track` runs every env step, and for 2 joints numpy's
per-call overhead or Python floats cost more than the maths.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
from numba import njit

GAZE_ITERS = 8
GAZE_TOL = 1e-4  # rad of neck motion below which the gaze has converged
MIN_DET = 1e-9  # below this |det| of the 2x2 image Jacobian, no gaze step (target along an axis)


@njit(cache=True)
def gaze_step(cam_pos, cam_mat, axes, anchors, target, q, ranges):
    """One Gauss-Newton step of two neck joints towards `target` at the image centre.

    `cam_pos` (3), `cam_mat` (9, row-major) are the camera pose and `axes`, `anchors` (2 x 3)
    the two joints' world axes and anchors, all from the same kinematics, at the joint values
    `q` (2). Returns (stepped, q0, q1, u, v): the joint values after the step, within `ranges`
    ((low, high) per joint), and the target's angular offsets (u, v) from the optical axis
    before it; stepped is False (and q returned) where the Jacobian is singular. A joint the
    step would take past a limit stays at the limit and the other takes the least-squares step
    for what is left (the object kept as near the image centre as the neck allows).
    """
    tx, ty, tz = target[0], target[1], target[2]
    dx, dy, dz = tx - cam_pos[0], ty - cam_pos[1], tz - cam_pos[2]
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = (
        cam_mat[0], cam_mat[1], cam_mat[2], cam_mat[3], cam_mat[4], cam_mat[5], cam_mat[6],
        cam_mat[7], cam_mat[8],
    )  # fmt: skip
    lx = r00 * dx + r10 * dy + r20 * dz  # l = R^T (t - c): the columns of R are the camera axes
    ly = r01 * dx + r11 * dy + r21 * dz
    depth = -(r02 * dx + r12 * dy + r22 * dz)
    u, v = math.atan2(lx, depth), math.atan2(ly, depth)
    su, sv = 1.0 / (lx * lx + depth * depth), 1.0 / (ly * ly + depth * depth)
    jac = np.empty((2, 2))  # jac[k] = (du/dq_k, dv/dq_k)
    for k in range(2):
        ax, ay, az = axes[k, 0], axes[k, 1], axes[k, 2]
        wx, wy, wz = tx - anchors[k, 0], ty - anchors[k, 1], tz - anchors[k, 2]
        mx, my, mz = az * wy - ay * wz, ax * wz - az * wx, ay * wx - ax * wy  # -(a x w)
        dlx = r00 * mx + r10 * my + r20 * mz
        dly = r01 * mx + r11 * my + r21 * mz
        dlz = r02 * mx + r12 * my + r22 * mz
        jac[k, 0] = (depth * dlx + lx * dlz) * su
        jac[k, 1] = (depth * dly + ly * dlz) * sv
    j00, j10, j01, j11 = jac[0, 0], jac[0, 1], jac[1, 0], jac[1, 1]
    det = j00 * j11 - j01 * j10
    if abs(det) < MIN_DET:
        return False, q[0], q[1], u, v
    lo0, hi0, lo1, hi1 = ranges[0, 0], ranges[0, 1], ranges[1, 0], ranges[1, 1]
    q0 = q[0] + (j01 * v - j11 * u) / det  # q - J^-1 (u, v)
    q1 = q[1] + (j10 * u - j00 * v) / det
    if not lo0 <= q0 <= hi0:  # joint 0 at its limit; joint 1 least squares for the rest
        q0 = min(max(q0, lo0), hi0)
        ru, rv = u + j00 * (q0 - q[0]), v + j10 * (q0 - q[0])
        q1 = q[1] - (j01 * ru + j11 * rv) / (j01 * j01 + j11 * j11)
    elif not lo1 <= q1 <= hi1:
        q1 = min(max(q1, lo1), hi1)
        ru, rv = u + j01 * (q1 - q[1]), v + j11 * (q1 - q[1])
        q0 = min(max(q[0] - (j00 * ru + j10 * rv) / (j00 * j00 + j10 * j10), lo0), hi0)
    return True, q0, min(max(q1, lo1), hi1), u, v


@njit(cache=True)
def _track(
    cam_pos, cam_mat, axes, anchors, rows, neck, adr, target, ranges, lag, last, now, ctrl, act
):
    """`GazeTracker.track`'s step: the neck servo targets in `ctrl` (at `act`), one gaze step
    from the joint values (`neck` at `adr`; their axes and anchors at `rows`) plus the servo lag
    at the rate since the last call, whose time and angles `last` (valid flag, time, q0, q1)
    keeps."""
    joint_axes, joint_anchors, q = np.empty((2, 3)), np.empty((2, 3)), np.empty(2)
    for k in range(2):
        joint_axes[k], joint_anchors[k], q[k] = axes[rows[k]], anchors[rows[k]], neck[adr[k]]
    stepped, q0, q1, _, _ = gaze_step(
        cam_pos, cam_mat, joint_axes, joint_anchors, target, q, ranges
    )
    if not stepped:
        return
    had_last, then, last0, last1 = last[0] > 0.0, last[1], last[2], last[3]
    last[0], last[1], last[2], last[3] = 1.0, now, q0, q1
    if not had_last or now <= then:
        ctrl[act[0]], ctrl[act[1]] = q0, q1
        return
    lag0, lag1 = lag[0] / (now - then), lag[1] / (now - then)
    ctrl[act[0]] = min(max(q0 + lag0 * (q0 - last0), ranges[0, 0]), ranges[0, 1])
    ctrl[act[1]] = min(max(q1 + lag1 * (q1 - last1), ranges[1, 0]), ranges[1, 1])


def _joints_at(model: mujoco.MjModel, qpos_adr: np.ndarray) -> list[int]:
    """The joint ids of the (hinge) joints at these qpos addresses."""
    return [int(np.flatnonzero(model.jnt_qposadr == adr)[0]) for adr in qpos_adr]


def look_at(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    camera_id: int,
    neck_qpos: np.ndarray,
    neck_range: np.ndarray,
    target: np.ndarray,
) -> np.ndarray:
    """Set the neck joints (pitch, yaw addresses in `neck_qpos`) so the camera looks at `target`.

    Gauss-Newton on the analytic image Jacobian, clamped to the joint ranges; returns the joint
    values (also left in `data.qpos`, with the kinematics and camera poses updated).
    """
    joints = _joints_at(model, neck_qpos)
    target, ranges = np.asarray(target, dtype=float), np.asarray(neck_range, dtype=float)
    q = data.qpos[neck_qpos].astype(float)
    for _ in range(GAZE_ITERS):
        data.qpos[neck_qpos] = q
        mujoco.mj_kinematics(model, data)
        mujoco.mj_camlight(model, data)
        stepped, q0, q1, _, _ = gaze_step(
            data.cam_xpos[camera_id],
            data.cam_xmat[camera_id],
            data.xaxis[joints],
            data.xanchor[joints],
            target,
            q,
            ranges,
        )
        if not stepped:
            break
        if max(abs(q0 - q[0]), abs(q1 - q[1])) < GAZE_TOL:
            break  # converged, or held at a limit
        q = np.array([q0, q1])
    data.qpos[neck_qpos] = q
    mujoco.mj_kinematics(model, data)
    mujoco.mj_camlight(model, data)
    return q


class GazeTracker:
    """Keeps a target at the head camera's image centre during an episode: each call, one
    linearised gaze step from the current kinematics gives the neck angles, and the servo targets
    lead them by the servo's lag at their current rate.

    The neck's position servos (u = kp (ctrl - q) - kv dq/dt, with joint damping b) trail a
    ramp at rate r by (kv + b) r / kp; while the torso turns, the target angles ramp, so the
    servo targets are the angles plus that lag at the rate of the last two calls.
    Bound to one MjData, whose buffers never move: the rows it reads are views taken once.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        camera_id: int,
        neck_qpos: np.ndarray,
        neck_range: np.ndarray,
        neck_actuators: np.ndarray,
    ):
        joints = _joints_at(model, neck_qpos)
        self._model, self._data, self._camera_id = model, data, camera_id
        self._neck_qpos, self._neck_range = neck_qpos, np.asarray(neck_range, dtype=float)
        self._cam_pos, self._cam_mat = data.cam_xpos[camera_id], data.cam_xmat[camera_id]
        first, last = min(joints), max(joints)  # one view of the rows from first to last joint
        self._axes, self._anchors = data.xaxis[first : last + 1], data.xanchor[first : last + 1]
        self._rows = np.array([j - first for j in joints], dtype=np.int64)
        self._ctrl = data.ctrl
        low, high = int(min(neck_qpos)), int(max(neck_qpos))  # one view from first to last joint
        self._neck = data.qpos[low : high + 1]
        self._adr = np.array([int(adr) - low for adr in neck_qpos], dtype=np.int64)
        self._act = np.array([int(act) for act in neck_actuators], dtype=np.int64)
        damping = -model.actuator_biasprm[neck_actuators, 2]  # kv (the bias is -kp q - kv dq/dt)
        damping += model.dof_damping[model.jnt_dofadr[joints]]
        self._lag = damping / model.actuator_gainprm[neck_actuators, 0]  # s
        self._target = np.zeros(3)
        self._last = np.zeros(4)  # valid flag, time and angles of the last call

    def fixate(self, target: np.ndarray) -> None:
        """Look at `target` (world, 3) now and track it from now on: an episode's start.

        The neck is set (`look_at`, joint values and servo targets) from the current posture,
        whatever moved the torso since the reset last aimed the head.
        """
        self._target[:] = target
        self._last[0] = 0.0
        model, data = self._model, self._data
        q = look_at(model, data, self._camera_id, self._neck_qpos, self._neck_range, target)
        self._ctrl[self._act] = q

    def track(self) -> None:
        """Set the neck servo targets one gaze step from the current joint values towards the
        target, from the kinematics in the data as `mj_step` leaves them (camera poses included:
        those of its last substep's start, one substep behind the joint values, a lead of 5 ms
        beside the servo lag's 50-60 ms)."""
        _track(
            self._cam_pos, self._cam_mat, self._axes, self._anchors, self._rows, self._neck,
            self._adr, self._target, self._neck_range, self._lag, self._last, self._data.time,
            self._ctrl, self._act,
        )  # fmt: skip
