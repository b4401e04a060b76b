"""The compiled arithmetic of `IKSolver`: a serial chain's kinematics and site Jacobian, and the
damped least-squares iterations on them, as one numba call per solve (docs/task.md section 4).

As MuJoCo calls, one IK step was two dozen Python binding calls that cost more than their maths,
and the env takes one every step. The kinematics are `mj_kinematics`': each body's frame from
its parent's, then its joints in order, a hinge turning by q - qpos0 about its anchor, a slide
moving along its axis; the Jacobian columns are a hinge's axis x (site - anchor) and its axis,
a slide's axis and zero.

Layouts (float64): `bodies` rows (root first) are pos (3), quat (4), number of joints; `joints`
rows (in chain order) type, axis (3), pos (3), qpos0; `site` is the site's position in its
body (3) and the conjugate of its orientation there (4); `options` max_iters, pos_tol,
rot_tol, damping, rot_weight, max_step, posture_gain; `out` receives the position error, the
rotation error, the iterations and whether it converged.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

SLIDE = 2.0  # mujoco.mjtJoint.mjJNT_SLIDE; the chain's other joints are hinges
MIN_DIAG = 1e-15  # mjMINVAL: the Cholesky factor's smallest diagonal entry


@njit(cache=True, inline="always")
def _mul(aw, ax, ay, az, bw, bx, by, bz):
    """The quaternion product a b."""
    return (
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    )


@njit(cache=True, inline="always")
def _rotate(w, x, y, z, vx, vy, vz):
    """The vector v rotated by the unit quaternion (w, x, y, z): v + 2 u x (u x v + w v)."""
    tx = y * vz - z * vy + w * vx
    ty = z * vx - x * vz + w * vy
    tz = x * vy - y * vx + w * vz
    return (
        vx + 2.0 * (y * tz - z * ty),
        vy + 2.0 * (z * tx - x * tz),
        vz + 2.0 * (x * ty - y * tx),
    )


@njit(cache=True, inline="always")
def _normalized(w, x, y, z):
    """The quaternion scaled to unit length, as mju_normalize4 (unchanged within 1e-15 of it)."""
    norm = math.sqrt(w * w + x * x + y * y + z * z)
    if abs(norm - 1.0) <= MIN_DIAG:
        return w, x, y, z
    inv = 1.0 / norm
    return w * inv, x * inv, y * inv, z * inv


@njit(cache=True)
def _kinematics(bodies, joints, site, qc, anchors, axes):
    """The site's world position and its body's world quaternion at chain joint values `qc`;
    each joint's world anchor and axis written to `anchors` and `axes`."""
    px = py = pz = 0.0
    qw, qx, qy, qz = 1.0, 0.0, 0.0, 0.0
    j = 0
    for b in range(bodies.shape[0]):
        row = bodies[b]
        dx, dy, dz = _rotate(qw, qx, qy, qz, row[0], row[1], row[2])
        px, py, pz = px + dx, py + dy, pz + dz
        qw, qx, qy, qz = _mul(qw, qx, qy, qz, row[3], row[4], row[5], row[6])
        for _ in range(int(row[7])):
            jr = joints[j]
            ax, ay, az = _rotate(qw, qx, qy, qz, jr[1], jr[2], jr[3])
            ox, oy, oz = _rotate(qw, qx, qy, qz, jr[4], jr[5], jr[6])
            ox, oy, oz = px + ox, py + oy, pz + oz
            anchors[j, 0], anchors[j, 1], anchors[j, 2] = ox, oy, oz
            axes[j, 0], axes[j, 1], axes[j, 2] = ax, ay, az
            angle = qc[j] - jr[7]
            if jr[0] == SLIDE:
                px, py, pz = px + ax * angle, py + ay * angle, pz + az * angle
            else:  # turn about the anchor
                s = math.sin(0.5 * angle)
                qw, qx, qy, qz = _mul(
                    qw, qx, qy, qz, math.cos(0.5 * angle), jr[1] * s, jr[2] * s, jr[3] * s
                )
                rx, ry, rz = _rotate(qw, qx, qy, qz, jr[4], jr[5], jr[6])
                px, py, pz = ox - rx, oy - ry, oz - rz
            j += 1
        qw, qx, qy, qz = _normalized(qw, qx, qy, qz)
    sx, sy, sz = _rotate(qw, qx, qy, qz, site[0], site[1], site[2])
    return px + sx, py + sy, pz + sz, qw, qx, qy, qz


@njit(cache=True)
def _rotation_vector(w, x, y, z):
    """The rotation vector (axis times angle in (-pi, pi]) of a unit quaternion, as mju_quat2Vel."""
    sin_half = math.sqrt(x * x + y * y + z * z)
    if sin_half < MIN_DIAG:
        return 0.0, 0.0, 0.0
    angle = 2.0 * math.atan2(sin_half, w)
    if angle > math.pi:
        angle -= 2.0 * math.pi
    scale = angle / sin_half
    return x * scale, y * scale, z * scale


@njit(cache=True)
def _dls_step(jac, err, pull, damping, normal, dual, dq):
    """dq = J^T (J J^T + damping^2 I)^-1 (e - J pull) + pull: the damped least-squares step, with
    `pull` moved into J's nullspace; the 6x6 system solved by Cholesky (in `normal`)."""
    n = jac.shape[1]
    for r in range(6):
        acc = err[r]
        for i in range(n):
            acc -= jac[r, i] * pull[i]
        dual[r] = acc
        for c in range(r + 1):
            acc = 0.0
            for i in range(n):
                acc += jac[r, i] * jac[c, i]
            normal[r, c] = acc
        normal[r, r] += damping * damping
    for c in range(6):  # the lower factor L, in place
        acc = normal[c, c]
        for k in range(c):
            acc -= normal[c, k] * normal[c, k]
        diag = math.sqrt(max(acc, MIN_DIAG))
        normal[c, c] = diag
        for r in range(c + 1, 6):
            acc = normal[r, c]
            for k in range(c):
                acc -= normal[r, k] * normal[c, k]
            normal[r, c] = acc / diag
    for r in range(6):  # L y = b
        acc = dual[r]
        for k in range(r):
            acc -= normal[r, k] * dual[k]
        dual[r] = acc / normal[r, r]
    for r in range(5, -1, -1):  # L^T x = y
        acc = dual[r]
        for k in range(r + 1, 6):
            acc -= normal[k, r] * dual[k]
        dual[r] = acc / normal[r, r]
    for i in range(n):
        acc = pull[i]
        for r in range(6):
            acc += jac[r, i] * dual[r]
        dq[i] = acc


@njit(cache=True)
def solve(
    bodies, joints, site, qc, ik, q, lower, upper, target_pos, target_quat, options, posture, out
):
    """Damped least-squares iterations of the IK joints `q` (in place) towards the site pose
    (target_pos, target_quat: w, x, y, z, any length); `qc` holds the chain's joint values
    (those of the IK joints, at `ik` in it (-1: not on the chain), are overwritten).

    Each iteration: the pose error e = [target - site; rot_weight x the body's rotation vector
    error], the step J^T (J J^T + damping^2 I)^-1 e (rotation rows of J weighted alike) plus the
    posture pull in J's nullspace; joints on a limit the step pushes further are frozen and the
    step redone; the step scaled to at most max_step rad, q clamped to the limits. It stops when
    both errors are within the tolerances or after max_iters steps.
    """
    n = q.shape[0]
    max_iters = int(options[0])
    pos_tol, rot_tol, damping, rot_weight, max_step, gain = options[1:7]
    anchors = np.empty((joints.shape[0], 3))
    axes = np.empty((joints.shape[0], 3))
    jac, err = np.empty((6, n)), np.empty(6)
    normal, dual = np.empty((6, 6)), np.empty(6)
    dq, pull = np.empty(n), np.zeros(n)
    blocked = np.zeros(n, np.bool_)
    # the body orientation that puts the site at the target: target x conj(site in body)
    tw, tx, ty, tz = _normalized(target_quat[0], target_quat[1], target_quat[2], target_quat[3])
    tw, tx, ty, tz = _mul(tw, tx, ty, tz, site[3], site[4], site[5], site[6])
    tw, tx, ty, tz = _normalized(tw, tx, ty, tz)
    iterations = 0
    while True:
        for i in range(n):
            if ik[i] >= 0:
                qc[ik[i]] = q[i]
        sx, sy, sz, bw, bx, by, bz = _kinematics(bodies, joints, site, qc, anchors, axes)
        ex, ey, ez = target_pos[0] - sx, target_pos[1] - sy, target_pos[2] - sz
        pos_norm = math.sqrt(ex * ex + ey * ey + ez * ez)
        # rotation error in the body frame: conj(body) x body target, as a rotation vector
        rx, ry, rz = _rotation_vector(*_mul(bw, -bx, -by, -bz, tw, tx, ty, tz))
        rot_norm = math.sqrt(rx * rx + ry * ry + rz * rz)
        converged = pos_norm <= pos_tol and rot_norm <= rot_tol
        if converged or iterations >= max_iters:
            out[0], out[1], out[2], out[3] = pos_norm, rot_norm, iterations, converged
            return
        wx, wy, wz = _rotate(bw, bx, by, bz, rx, ry, rz)
        err[0], err[1], err[2] = ex, ey, ez
        err[3], err[4], err[5] = rot_weight * wx, rot_weight * wy, rot_weight * wz
        for i in range(n):
            c = ik[i]
            if c < 0:  # a joint off the chain does not move the site
                jac[:, i] = 0.0
                continue
            ax, ay, az = axes[c, 0], axes[c, 1], axes[c, 2]
            if joints[c, 0] == SLIDE:
                jac[0, i], jac[1, i], jac[2, i] = ax, ay, az
                jac[3, i] = jac[4, i] = jac[5, i] = 0.0
            else:
                dx, dy, dz = sx - anchors[c, 0], sy - anchors[c, 1], sz - anchors[c, 2]
                # axis x (site - anchor)
                jac[0, i], jac[1, i] = ay * dz - az * dy, az * dx - ax * dz
                jac[2, i] = ax * dy - ay * dx
                jac[3, i], jac[4, i], jac[5, i] = rot_weight * ax, rot_weight * ay, rot_weight * az
            pull[i] = gain * (posture[i] - q[i]) if gain > 0.0 else 0.0
        _dls_step(jac, err, pull, damping, normal, dual, dq)
        any_blocked = False
        for i in range(n):  # joints on a limit that the step pushes further out are frozen
            blocked[i] = (q[i] <= lower[i] and dq[i] < 0.0) or (q[i] >= upper[i] and dq[i] > 0.0)
            if blocked[i]:
                any_blocked = True
                jac[:, i] = 0.0
                pull[i] = 0.0
        if any_blocked:
            _dls_step(jac, err, pull, damping, normal, dual, dq)
            for i in range(n):
                if blocked[i]:
                    dq[i] = 0.0
        step = 0.0
        for i in range(n):
            step = max(step, abs(dq[i]))
        scale = max_step / step if step > max_step else 1.0
        for i in range(n):
            q[i] = min(max(q[i] + scale * dq[i], lower[i]), upper[i])
        iterations += 1
