"""Damped least-squares inverse kinematics of a site on the MuJoCo Jacobian (SPEC section 5)."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from icub_grasp_env.planning.rotations import rotation_error

_ONE_DOF_JOINTS = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))


@dataclass(frozen=True)
class IKResult:
    """An IK solution: joint values (`joint_ids` order), residual errors, whether it met the tol."""

    qpos: np.ndarray
    pos_error: float  # m, distance from the site to the target position
    rot_error: float  # rad, angle of the rotation from the site to the target orientation
    converged: bool
    iterations: int


def _target_matrix(target_rot: np.ndarray) -> np.ndarray:
    """A 3x3 rotation matrix from a 3x3 matrix or a unit quaternion (w, x, y, z)."""
    target_rot = np.asarray(target_rot, dtype=float)
    if target_rot.shape == (4,):
        mat = np.empty(9)
        mujoco.mju_quat2Mat(mat, target_rot / np.linalg.norm(target_rot))
        return mat.reshape(3, 3)
    if target_rot.shape in ((3, 3), (9,)):
        return target_rot.reshape(3, 3)
    raise ValueError(
        f"target_rot must be a 3x3 rotation matrix or a (w, x, y, z) quaternion, got shape "
        f"{target_rot.shape}"
    )


def _dls_step(
    jac: np.ndarray, err: np.ndarray, damped_eye: np.ndarray, pull: np.ndarray | None
) -> np.ndarray:
    """Damped least-squares step J^T (J J^T + l^2 I)^-1 e, plus `pull` projected into J's nullspace.

    The nullspace projector is N = I - J^T (J J^T + l^2 I)^-1 J.
    """
    if pull is None:
        return jac.T @ np.linalg.solve(jac @ jac.T + damped_eye, err)
    solve = np.linalg.solve(jac @ jac.T + damped_eye, np.column_stack([err, jac @ pull]))
    return jac.T @ (solve[:, 0] - solve[:, 1]) + pull


class IKSolver:
    """Pre-computed addresses for repeated solves of one site over one set of 1-DoF joints.

    Build one per model and call `solve` every step with a scratch MjData whose other joints
    (and free bodies) hold the simulation's values; `solve_ik` is the one-shot form.
    """

    def __init__(self, model: mujoco.MjModel, site: int | str, joint_ids) -> None:
        """Resolve the site and joints, and read the joint limits."""
        self.model = model
        self.site_id = model.site(site).id if isinstance(site, str) else int(site)
        if not 0 <= self.site_id < model.nsite:
            raise ValueError(f"site id {self.site_id} out of range: the model has {model.nsite}")
        ids = np.asarray(
            [model.joint(j).id if isinstance(j, str) else int(j) for j in joint_ids], dtype=int
        )
        if len(ids) == 0:
            raise ValueError("joint_ids is empty: give the ids or names of the joints IK may move")
        bad = [model.joint(i).name for i in ids if model.jnt_type[i] not in _ONE_DOF_JOINTS]
        if bad:
            raise ValueError(f"IK takes hinge or slide joints only; not these: {bad}")
        self.joint_ids = ids
        self.qpos_adr = model.jnt_qposadr[ids]
        self.dof_adr = model.jnt_dofadr[ids]
        limited = model.jnt_limited[ids].astype(bool)
        self.lower = np.where(limited, model.jnt_range[ids, 0], -np.inf)
        self.upper = np.where(limited, model.jnt_range[ids, 1], np.inf)
        self._jacp = np.zeros((3, model.nv))
        self._jacr = np.zeros((3, model.nv))

    def solve(
        self,
        data: mujoco.MjData,
        target_pos: np.ndarray,
        target_rot: np.ndarray,
        q_init: np.ndarray | None = None,
        *,
        max_iters: int = 50,
        pos_tol: float = 1e-4,
        rot_tol: float = 1e-3,
        damping: float = 1e-3,
        rot_weight: float = 0.2,
        max_step: float = 0.3,
        posture: np.ndarray | None = None,
        posture_gain: float = 0.0,
    ) -> IKResult:
        """Move the joints of `data` (a scratch MjData) until the site reaches the target pose.

        Each iteration takes the damped least-squares step dq = J^T (J J^T + damping^2 I)^-1 e on
        the 6-D error e = [position error; rot_weight x rotation vector error] (rotation rows of
        J scaled alike), plus, with posture_gain > 0, posture_gain x (posture - q) projected into
        the task's nullspace; the step is scaled to at most `max_step` rad and q is clamped to the
        joint limits. Joints outside `joint_ids` keep their values in `data`; only `data` changes.
        """
        model, data_q = self.model, data.qpos
        q = data_q[self.qpos_adr].copy() if q_init is None else np.array(q_init, dtype=float)
        if q.shape != self.qpos_adr.shape:
            raise ValueError(f"q_init must have {len(self.qpos_adr)} values, got {q.shape}")
        target_pos = np.asarray(target_pos, dtype=float).reshape(3)
        target_mat = _target_matrix(target_rot)
        q = np.clip(q, self.lower, self.upper)
        weights = np.array([1.0, 1.0, 1.0, rot_weight, rot_weight, rot_weight])
        eye6 = (damping**2) * np.eye(6)
        use_posture = posture is not None and posture_gain > 0.0
        if use_posture and np.shape(posture) != q.shape:
            raise ValueError(f"posture must have {len(q)} values, got {np.shape(posture)}")
        iterations = 0
        while True:
            data_q[self.qpos_adr] = q
            mujoco.mj_kinematics(model, data)
            pos_err = target_pos - data.site_xpos[self.site_id]
            rot_err = rotation_error(target_mat, data.site_xmat[self.site_id].reshape(3, 3))
            pos_norm, rot_norm = float(np.linalg.norm(pos_err)), float(np.linalg.norm(rot_err))
            converged = pos_norm <= pos_tol and rot_norm <= rot_tol
            if converged or iterations >= max_iters:
                return IKResult(q, pos_norm, rot_norm, converged, iterations)
            mujoco.mj_comPos(model, data)  # the Jacobian needs the com-based dof motions
            mujoco.mj_jacSite(model, data, self._jacp, self._jacr, self.site_id)
            jac = np.vstack([self._jacp[:, self.dof_adr], self._jacr[:, self.dof_adr]])
            jac *= weights[:, None]
            err = np.concatenate([pos_err, rot_err]) * weights
            pull = posture_gain * (posture - q) if use_posture else None
            dq = _dls_step(jac, err, eye6, pull)
            # joints on a limit that the step pushes further out are frozen, and the step redone
            blocked = ((q <= self.lower) & (dq < 0.0)) | ((q >= self.upper) & (dq > 0.0))
            if blocked.any():
                jac[:, blocked] = 0.0
                if pull is not None:
                    pull[blocked] = 0.0
                dq = _dls_step(jac, err, eye6, pull)
                dq[blocked] = 0.0
            step = float(np.max(np.abs(dq)))
            if step > max_step:
                dq *= max_step / step
            q = np.clip(q + dq, self.lower, self.upper)
            iterations += 1


def solve_ik(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    site: int | str,
    joint_ids,
    target_pos: np.ndarray,
    target_rot: np.ndarray,
    q_init: np.ndarray | None = None,
    **options,
) -> IKResult:
    """One-shot IK of `site` to (target_pos, target_rot: 3x3 or wxyz quaternion); see IKSolver."""
    return IKSolver(model, site, joint_ids).solve(data, target_pos, target_rot, q_init, **options)
