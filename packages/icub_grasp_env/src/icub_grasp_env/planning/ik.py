"""Damped least-squares IK of a site on the MuJoCo Jacobian (docs/task.md section 4)."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

_ONE_DOF_JOINTS = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))
_EYE6 = np.eye(6)
# `solve`'s defaults, which `track` uses
POS_TOL = 1e-4  # m
ROT_TOL = 1e-3  # rad
DAMPING = 1e-3
ROT_WEIGHT = 0.2
MAX_STEP = 0.3  # rad
_VIEWS = (
    "_jacp",
    "_jacr",
    "_jac_rot",
    "_normal_flat",
    "_pos_err",
    "_rot_err",
    "_data",
    "_qpos",
    "_site_xpos",
    "_body_xquat",
)


def chain_model(model: mujoco.MjModel, site: int | str) -> mujoco.MjModel:
    """The kinematic chain from the world to `site`: its bodies (frames and inertia), their
    joints and the site, nothing else, under the same names.

    Its site pose at any joint values is the full model's (the rest of the tree does not move
    it), for a fraction of the cost of the full model's kinematics and a far smaller MjData:
    an `IKSolver` on all of its joints runs on it without gathering them from a larger qpos.
    """
    site_id = model.site(site).id
    chain, body = [], int(model.site_bodyid[site_id])
    while body != 0:
        chain.append(body)
        body = int(model.body_parentid[body])
    joints = [
        j
        for b in chain
        for j in range(model.body_jntadr[b], model.body_jntadr[b] + model.body_jntnum[b])
    ]
    bad = [model.joint(j).name for j in joints if model.jnt_type[j] not in _ONE_DOF_JOINTS]
    if bad:
        raise ValueError(f"chain_model takes chains of hinge and slide joints; not these: {bad}")
    spec = mujoco.MjSpec()
    spec.compiler.degree = False  # the compiled model's values are radians
    parent = spec.worldbody
    for b in reversed(chain):
        parent = parent.add_body(
            name=model.body(b).name,
            pos=model.body_pos[b],
            quat=model.body_quat[b],
            mass=model.body_mass[b],
            ipos=model.body_ipos[b],
            iquat=model.body_iquat[b],
            inertia=model.body_inertia[b],
            explicitinertial=True,
        )
        for j in range(model.body_jntadr[b], model.body_jntadr[b] + model.body_jntnum[b]):
            parent.add_joint(
                name=model.joint(j).name,
                type=mujoco.mjtJoint(model.jnt_type[j]),
                axis=model.jnt_axis[j],
                pos=model.jnt_pos[j],
                range=model.jnt_range[j],
                limited=mujoco.mjtLimited(int(model.jnt_limited[j])),
                ref=model.qpos0[model.jnt_qposadr[j]],
            )
    parent.add_site(
        name=model.site(site_id).name, pos=model.site_pos[site_id], quat=model.site_quat[site_id]
    )
    return spec.compile()


@dataclass(frozen=True)
class IKResult:
    """An IK solution: joint values (`joint_ids` order), residual errors, whether it met the tol."""

    qpos: np.ndarray
    pos_error: float  # m, distance from the site to the target position
    rot_error: float  # rad, angle of the rotation from the site to the target orientation
    converged: bool
    iterations: int


def _target_quat(target_rot: np.ndarray) -> np.ndarray:
    """A unit quaternion (w, x, y, z) from a 3x3 rotation matrix or a quaternion of any length."""
    target_rot = np.array(target_rot, dtype=float)  # a copy: a quaternion is normalised in place
    if target_rot.shape == (4,):
        if mujoco.mju_normalize4(target_rot) < mujoco.mjMINVAL:
            raise ValueError("target_rot is a zero quaternion: give a unit (w, x, y, z) quaternion")
        return target_rot
    if target_rot.shape in ((3, 3), (9,)):
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, target_rot.reshape(9))
        return quat
    raise ValueError(
        f"target_rot must be a 3x3 rotation matrix or a (w, x, y, z) quaternion, got shape "
        f"{target_rot.shape}"
    )


class IKSolver:
    """Pre-computed addresses and work buffers for repeated solves of one site over 1-DoF joints.

    Build one per model and call `solve` (or `track`, its lean one-iteration form, every env
    step) with a scratch MjData whose other joints (and free bodies) hold the simulation's
    values; `solve_ik` is the one-shot form. Each iteration is a handful of MuJoCo C calls on
    preallocated arrays, so a solver is not shared between threads.
    """

    def __init__(self, model: mujoco.MjModel, site: int | str, joint_ids) -> None:
        """Resolve the site and joints, read the joint limits and allocate the work buffers."""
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
        # the joints are all of the model's, in order (a `chain_model`): q is the whole qpos and
        # the site Jacobian has no other columns, so neither is gathered nor scattered
        order = np.arange(len(ids))
        self._whole = (
            model.nq == model.nv == len(ids)
            and np.array_equal(self.qpos_adr, order)
            and np.array_equal(self.dof_adr, order)
        )
        limited = model.jnt_limited[ids].astype(bool)
        self.lower = np.where(limited, model.jnt_range[ids, 0], -np.inf)
        self.upper = np.where(limited, model.jnt_range[ids, 1], np.inf)
        self._lower_list, self._upper_list = self.lower.tolist(), self.upper.tolist()
        self._body_id = int(model.site_bodyid[self.site_id])
        self._site_conj = np.empty(4)  # the site's orientation in its body, conjugated
        mujoco.mju_negQuat(self._site_conj, model.site_quat[self.site_id])
        self._jac = np.zeros((6, len(ids)))  # the IK joints' columns, rotation rows weighted
        # position rows, then rotation rows, over every dof (the IK's own with `_whole`)
        self._site_jac = self._jac if self._whole else np.zeros((6, model.nv))
        self._normal = np.zeros((6, 6))  # J J^T + damping^2 I, then its Cholesky factor
        self._err = np.zeros(6)  # position error, then (weighted) rotation vector error
        self._local_err = np.zeros(3)  # the rotation error in the body frame
        self._dual = np.zeros(6)  # (J J^T + damping^2 I)^-1 e
        self._dq = np.zeros(len(ids))  # the step
        self._body_target = np.zeros(4)  # track's body orientation that puts the site on target
        self._damped_eye = ((DAMPING**2) * _EYE6).reshape(-1)  # flat, as `_dls_step` adds it
        self._make_views()

    def _make_views(self) -> None:
        """Views of the buffers' row blocks; no MjData bound yet."""
        self._jacp, self._jacr = self._site_jac[:3], self._site_jac[3:]
        self._jac_rot = self._jac[3:].reshape(-1)  # flat views, for MuJoCo's vector calls
        self._normal_flat = self._normal.reshape(-1)
        self._pos_err, self._rot_err = self._err[:3], self._err[3:]
        self._data: mujoco.MjData | None = None

    def __getstate__(self) -> dict:
        """Copy and pickle the buffers only: a copied array is no view of its copied base."""
        return {k: v for k, v in self.__dict__.items() if k not in _VIEWS}

    def __setstate__(self, state: dict) -> None:
        """Restore the buffers and rebuild their views."""
        self.__dict__.update(state)
        if self._whole:
            self._site_jac = self._jac  # one buffer, as __init__ made it
        self._make_views()

    def _bind(self, data: mujoco.MjData) -> None:
        """Keep views of qpos, the site position and its body's quaternion (buffers never move)."""
        if data is not self._data:
            self._data = data
            self._qpos = data.qpos
            self._site_xpos = data.site_xpos[self.site_id]
            self._body_xquat = data.xquat[self._body_id]

    def _pose_error(self, target_pos: np.ndarray, body_target: np.ndarray) -> float:
        """Position error (target - site) and body-frame rotation error; the position's norm.

        `body_target` is the body orientation that puts the site at the target orientation, so
        the rotation error is that of the body, read from its quaternion; its norm is
        `mju_norm3(self._local_err)`, left to the caller (`track` needs it only sometimes).
        """
        mujoco.mju_sub3(self._pos_err, target_pos, self._site_xpos)
        mujoco.mju_subQuat(self._local_err, body_target, self._body_xquat)
        return mujoco.mju_norm3(self._pos_err)

    def _weighted_rotation_error(self, rot_weight: float) -> None:
        """The error's rotation part: the body-frame error in world axes, times `rot_weight`."""
        mujoco.mju_rotVecQuat(self._rot_err, self._local_err, self._body_xquat)
        mujoco.mju_scl3(self._rot_err, self._rot_err, rot_weight)

    def _weighted_jacobian(self, data: mujoco.MjData, rot_weight: float) -> np.ndarray:
        """The site Jacobian over the IK joints, rotation rows scaled by `rot_weight` (6 x n)."""
        mujoco.mj_comPos(self.model, data)  # the Jacobian needs the com-based dof motions
        mujoco.mj_jacSite(self.model, data, self._jacp, self._jacr, self.site_id)
        if not self._whole:
            self._site_jac.take(self.dof_adr, axis=1, out=self._jac, mode="clip")
        mujoco.mju_scl(self._jac_rot, self._jac_rot, rot_weight)
        return self._jac

    def _dls_step(
        self, jac: np.ndarray, damped_eye: np.ndarray, pull: np.ndarray | None
    ) -> np.ndarray:
        """Damped least-squares step J^T (J J^T + l^2 I)^-1 e, plus `pull` in J's nullspace.

        With the nullspace projector N = I - J^T (J J^T + l^2 I)^-1 J, the step with a pull is
        J^T (J J^T + l^2 I)^-1 (e - J pull) + pull; the 6x6 system is solved by Cholesky. The
        step is written to the solver's step buffer; `damped_eye` is l^2 I, flat (36,).
        """
        normal, dual, dq = self._normal, self._dual, self._dq
        mujoco.mju_mulMatMatT(normal, jac, jac)
        mujoco.mju_addTo(self._normal_flat, damped_eye)
        mujoco.mju_cholFactor(normal, mujoco.mjMINVAL)
        mujoco.mju_cholSolve(dual, normal, self._err if pull is None else self._err - jac @ pull)
        mujoco.mju_mulMatTVec(dq, jac, dual)
        if pull is not None:
            dq += pull
        return dq

    def _move_to(self, data: mujoco.MjData, q: np.ndarray) -> None:
        """Set the joints of the bound `data` to q and compute its kinematics."""
        if self._whole:
            self._qpos[:] = q
        else:
            self._qpos[self.qpos_adr] = q
        mujoco.mj_kinematics(self.model, data)

    def _iterate(
        self,
        data: mujoco.MjData,
        q: np.ndarray,
        damped_eye: np.ndarray,
        rot_weight: float,
        max_step: float,
        pull: np.ndarray | None,
    ) -> None:
        """One step of q (in place) from the pose error `_pose_error` left at the data's q."""
        jac = self._weighted_jacobian(data, rot_weight)
        self._weighted_rotation_error(rot_weight)
        dq = self._dls_step(jac, damped_eye, pull)
        lower, upper = self.lower, self.upper
        values = q.tolist()  # a float loop over a few joints beats four numpy calls
        if any(map(float.__le__, values, self._lower_list)) or any(
            map(float.__ge__, values, self._upper_list)
        ):
            # joints on a limit that the step pushes further out are frozen, the step redone
            blocked = ((q <= lower) & (dq < 0.0)) | ((q >= upper) & (dq > 0.0))
            if blocked.any():
                jac[:, blocked] = 0.0
                if pull is not None:
                    pull[blocked] = 0.0
                dq = self._dls_step(jac, damped_eye, pull)
                dq[blocked] = 0.0
        if mujoco.mju_L1(dq) > max_step:  # the L1 norm bounds the largest |dq_i|
            step = float(np.abs(dq).max())
            if step > max_step:
                dq *= max_step / step
        mujoco.mju_addTo(q, dq)
        self._clamp(q)

    def _clamp(self, q: np.ndarray) -> None:
        """Clip q to the joint limits in place."""
        np.maximum(q, self.lower, out=q)
        np.minimum(q, self.upper, out=q)

    def solve(
        self,
        data: mujoco.MjData,
        target_pos: np.ndarray,
        target_rot: np.ndarray,
        q_init: np.ndarray | None = None,
        *,
        max_iters: int = 50,
        pos_tol: float = POS_TOL,
        rot_tol: float = ROT_TOL,
        damping: float = DAMPING,
        rot_weight: float = ROT_WEIGHT,
        max_step: float = MAX_STEP,
        posture: np.ndarray | None = None,
        posture_gain: float = 0.0,
    ) -> IKResult:
        """Move the joints of `data` (a scratch MjData) until the site reaches the target pose.

        `target_rot` is a 3x3 rotation matrix or a (w, x, y, z) quaternion. Each iteration takes
        the damped least-squares step dq = J^T (J J^T + damping^2 I)^-1 e on the 6-D error
        e = [position error; rot_weight x rotation vector error] (rotation rows of J scaled
        alike), plus, with posture_gain > 0, posture_gain x (posture - q) projected into the
        task's nullspace; the step is scaled to at most `max_step` rad and q is clamped to the
        joint limits. Joints outside `joint_ids` keep their values in `data`; only `data` changes.
        """
        q = data.qpos[self.qpos_adr].copy() if q_init is None else np.array(q_init, dtype=float)
        if q.shape != self.qpos_adr.shape:
            raise ValueError(f"q_init must have {len(self.qpos_adr)} values, got {q.shape}")
        target_pos = np.asarray(target_pos, dtype=float).reshape(3)
        target_quat = _target_quat(target_rot)
        use_posture = posture is not None and posture_gain > 0.0
        if use_posture and np.shape(posture) != q.shape:
            raise ValueError(f"posture must have {len(q)} values, got {np.shape(posture)}")
        self._bind(data)
        self._clamp(q)
        body_target = np.empty(4)
        mujoco.mju_mulQuat(body_target, target_quat, self._site_conj)
        damped_eye = ((damping**2) * _EYE6).reshape(-1)
        iterations = 0
        while True:
            self._move_to(data, q)
            pos_norm = self._pose_error(target_pos, body_target)
            rot_norm = mujoco.mju_norm3(self._local_err)
            converged = pos_norm <= pos_tol and rot_norm <= rot_tol
            if converged or iterations >= max_iters:
                return IKResult(q, pos_norm, rot_norm, converged, iterations)
            pull = posture_gain * (posture - q) if use_posture else None
            self._iterate(data, q, damped_eye, rot_weight, max_step, pull)
            iterations += 1

    def track(
        self,
        data: mujoco.MjData,
        target_pos: np.ndarray,
        target_quat: np.ndarray,
        q: np.ndarray,
        *,
        at_q: bool = False,
    ) -> float:
        """One warm-started `solve` iteration with the default options, q updated in place.

        The same arithmetic as `solve(data, target_pos, target_quat, q, max_iters=1).qpos`
        (no step where q is already within the tolerances) without its checks, conversions and
        allocations: it runs every env step. q (float64, within the joint limits, as every
        solution is) holds the new joint values; target_pos is float64 (3,), target_quat a
        (w, x, y, z) quaternion; `at_q=True` says the data's kinematics are already those of
        q (as the last `solve` or `track` left them), which saves recomputing them. Returns
        the position error at the new q.
        """
        self._bind(data)
        body_target = self._body_target
        mujoco.mju_mulQuat(body_target, target_quat, self._site_conj)
        mujoco.mju_normalize4(body_target)  # |q p| = |q| for a unit p: target_quat normalised
        if not at_q:
            self._move_to(data, q)
        pos_norm = self._pose_error(target_pos, body_target)
        if pos_norm <= POS_TOL and mujoco.mju_norm3(self._local_err) <= ROT_TOL:
            return pos_norm
        self._iterate(data, q, self._damped_eye, ROT_WEIGHT, MAX_STEP, None)
        self._move_to(data, q)
        return mujoco.mju_dist3(target_pos, self._site_xpos)  # = norm3 of _pose_error's sub3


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
