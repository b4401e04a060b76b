"""Damped least-squares IK of a site over its chain's joints (docs/task.md section 4).

The iterations run compiled (`ik_kernel`) on the chain's kinematics, read from the model.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from icub_grasp_env.planning import ik_kernel

_ONE_DOF_JOINTS = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))
# `solve`'s defaults, which `track` uses
POS_TOL = 1e-4  # m
ROT_TOL = 1e-3  # rad
DAMPING = 1e-3
ROT_WEIGHT = 0.2
MAX_STEP = 0.3  # rad


def chain_model(model: mujoco.MjModel, site: int | str) -> mujoco.MjModel:
    """The kinematic chain from the world to `site`: its bodies (frames and inertia), their
    joints and the site, nothing else, under the same names.

    Its site pose at any joint values is the full model's (the rest of the tree does not move
    it), for a fraction of the cost of the full model's kinematics and a far smaller MjData: the
    scratch data of an `IKSolver`, which `solve` leaves at the solution's kinematics.
    """
    site_id = model.site(site).id
    _chain_joints(model, site_id)  # hinges and slides only
    spec = mujoco.MjSpec()
    spec.compiler.degree = False  # the compiled model's values are radians
    parent = spec.worldbody
    for b in _chain_bodies(model, site_id):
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
    """A quaternion (w, x, y, z) from a 3x3 rotation matrix or a nonzero quaternion of any
    length (the kernel normalises it, as `track`'s)."""
    target_rot = np.asarray(target_rot, dtype=float)
    if target_rot.shape == (4,):
        if mujoco.mju_norm(target_rot) < mujoco.mjMINVAL:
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
    """Damped least-squares IK of one site over 1-DoF joints, on its chain's compiled kinematics.

    Build one per model and call `solve` (or `track`, its lean one-iteration form, every env
    step) with a scratch MjData that holds the values of the chain's other joints; `solve_ik`
    is the one-shot form. A solve is one call of `ik_kernel.solve` on the chain from the world
    to the site (read from the model here), so a solver is not shared between threads.
    """

    def __init__(self, model: mujoco.MjModel, site: int | str, joint_ids) -> None:
        """Resolve the site and joints, read the chain and the joint limits."""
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
        chain = _chain_joints(model, self.site_id)
        self._bodies, self._joints, self._site = _chain_arrays(model, self.site_id, chain)
        on_chain, moved = {int(j): k for k, j in enumerate(chain)}, set(ids.tolist())
        self._ik = np.array([on_chain.get(int(j), -1) for j in ids], dtype=np.int64)
        fixed = [k for k, j in enumerate(chain) if int(j) not in moved]
        self._fixed = np.array(fixed, dtype=np.int64)  # chain joints IK does not move
        self._fixed_adr = model.jnt_qposadr[np.asarray(chain, dtype=int)[fixed]]
        self._qc = model.qpos0[model.jnt_qposadr[chain]].astype(float)  # the chain's joint values
        self._no_posture = np.zeros(len(ids))
        self._track_options = np.array(
            [1, POS_TOL, ROT_TOL, DAMPING, ROT_WEIGHT, MAX_STEP, 0.0], dtype=float
        )
        self._out = np.zeros(4)

    def _gather(self, data: mujoco.MjData) -> None:
        """The values of the chain's joints that IK does not move, from `data`."""
        if len(self._fixed):
            self._qc[self._fixed] = data.qpos[self._fixed_adr]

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
        joint limits. Joints outside `joint_ids` keep their values in `data`, which is left at
        the solution with its kinematics computed; only `data` changes.
        """
        q = data.qpos[self.qpos_adr].copy() if q_init is None else np.array(q_init, dtype=float)
        if q.shape != self.qpos_adr.shape:
            raise ValueError(f"q_init must have {len(self.qpos_adr)} values, got {q.shape}")
        target_pos = np.asarray(target_pos, dtype=float).reshape(3)
        target_quat = _target_quat(target_rot)
        use_posture = posture is not None and posture_gain > 0.0
        if use_posture and np.shape(posture) != q.shape:
            raise ValueError(f"posture must have {len(q)} values, got {np.shape(posture)}")
        self._clamp(q)
        options = np.array(
            [max_iters, pos_tol, rot_tol, damping, rot_weight, max_step,
             posture_gain if use_posture else 0.0],
            dtype=float,
        )  # fmt: skip
        pull_to = np.asarray(posture, dtype=float) if use_posture else self._no_posture
        self._gather(data)
        out = self._out
        ik_kernel.solve(
            self._bodies, self._joints, self._site, self._qc, self._ik, q, self.lower,
            self.upper, target_pos, target_quat, options, pull_to, out,
        )  # fmt: skip
        data.qpos[self.qpos_adr] = q
        mujoco.mj_kinematics(self.model, data)
        return IKResult(q, float(out[0]), float(out[1]), bool(out[3]), int(out[2]))

    def track(
        self, data: mujoco.MjData, target_pos: np.ndarray, target_quat: np.ndarray, q: np.ndarray
    ) -> float:
        """One warm-started `solve` iteration with the default options, q updated in place.

        The same arithmetic as `solve(data, target_pos, target_quat, q, max_iters=1).qpos`
        (no step where q is already within the tolerances) without its checks, conversions and
        the update of `data`, which is only read (the chain's other joints): it runs every env
        step. q (float64, within the joint limits, as every solution is) holds the new joint
        values; target_pos is float64 (3,), target_quat a float64 (w, x, y, z) quaternion of
        any length. Returns the position error at the new q.
        """
        self._gather(data)
        out = self._out
        ik_kernel.solve(
            self._bodies, self._joints, self._site, self._qc, self._ik, q, self.lower,
            self.upper, target_pos, target_quat, self._track_options, self._no_posture, out,
        )  # fmt: skip
        return out[0]


def _chain_bodies(model: mujoco.MjModel, site_id: int) -> list[int]:
    """The bodies from the world (excluded) to the site's body, root first."""
    bodies, body = [], int(model.site_bodyid[site_id])
    while body != 0:
        bodies.append(body)
        body = int(model.body_parentid[body])
    return bodies[::-1]


def _chain_joints(model: mujoco.MjModel, site_id: int) -> list[int]:
    """The joints from the world to the site's body, in chain order; hinges and slides only."""
    joints = [
        j
        for b in _chain_bodies(model, site_id)
        for j in range(model.body_jntadr[b], model.body_jntadr[b] + model.body_jntnum[b])
    ]
    bad = [model.joint(j).name for j in joints if model.jnt_type[j] not in _ONE_DOF_JOINTS]
    if bad:
        raise ValueError(
            f"IK takes chains of hinge and slide joints; not these: {bad} (on the chain to "
            f"site {model.site(site_id).name!r})"
        )
    return joints


def _chain_arrays(
    model: mujoco.MjModel, site_id: int, joints: list[int]
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """`ik_kernel`'s `bodies`, `joints` and `site` arrays of the chain to the site."""
    bodies = _chain_bodies(model, site_id)
    body_rows = np.array(
        [[*model.body_pos[b], *model.body_quat[b], model.body_jntnum[b]] for b in bodies],
        dtype=float,
    ).reshape(len(bodies), 8)
    joint_rows = np.array(
        [
            [model.jnt_type[j], *model.jnt_axis[j], *model.jnt_pos[j],
             model.qpos0[model.jnt_qposadr[j]]]
            for j in joints
        ],
        dtype=float,
    ).reshape(len(joints), 8)  # fmt: skip
    site_conj = np.empty(4)
    mujoco.mju_negQuat(site_conj, model.site_quat[site_id])
    return body_rows, joint_rows, np.concatenate([model.site_pos[site_id], site_conj])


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
