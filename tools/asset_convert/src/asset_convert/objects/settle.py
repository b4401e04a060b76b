"""Drop an object MJCF on a table in MuJoCo and measure whether it stays put."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

TIMESTEP = 0.005  # the env's physics step (docs/task.md section 1)
SETTLE_S = 1.0  # let the drop and bounce die out
HOLD_S = 2.0  # then measure motion over this long
DROP_GAP = 0.002  # m between the lowest point and the table at release


@dataclass(frozen=True)
class SettleResult:
    """Where the object came to rest and how much it moved afterwards."""

    quat: np.ndarray  # wxyz, body orientation after settling
    height: float  # m, body origin above the table top after settling
    tilt: float  # rad, rotation from the release orientation to the settled one
    moved: float  # m, origin displacement over HOLD_S after settling
    turned: float  # rad, rotation over HOLD_S after settling


def drop_spec(object_xml: Path) -> mujoco.MjSpec:
    """A table (top at z = 0) and the object's body attached on a free joint, as the env does."""
    spec = mujoco.MjSpec()
    spec.option.timestep = TIMESTEP
    spec.option.cone = mujoco.mjtCone.mjCONE_PYRAMIDAL
    spec.option.iterations = 20
    spec.worldbody.add_geom(
        name="table", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.5, 0.5, 0.05], pos=[0, 0, -0.05]
    )
    child = mujoco.MjSpec.from_file(str(object_xml))
    frame = spec.worldbody.add_frame()
    body = frame.attach_body(child.body("object"), "object/", "")
    body.add_freejoint(name="object_free")
    return spec


def angle_between(q0: np.ndarray, q1: np.ndarray) -> float:
    """The rotation angle (rad) taking unit quaternion q0 to q1."""
    return float(2.0 * np.arccos(np.clip(abs(np.dot(q0, q1)), 0.0, 1.0)))


def lowest_point(model: mujoco.MjModel, data: mujoco.MjData) -> float:
    """The lowest z of any colliding mesh vertex in the current pose."""
    lowest = np.inf
    for g in range(model.ngeom):
        mesh_id = model.geom_dataid[g]
        if model.geom_contype[g] == 0 or mesh_id < 0 or model.geom_bodyid[g] == 0:
            continue
        start, count = model.mesh_vertadr[mesh_id], model.mesh_vertnum[mesh_id]
        verts = model.mesh_vert[start : start + count]
        z = data.geom_xpos[g][2] + verts @ data.geom_xmat[g].reshape(3, 3)[2]
        lowest = min(lowest, float(z.min()))
    return lowest


def settle(model: mujoco.MjModel, quat: np.ndarray) -> SettleResult:
    """Release the object of a `drop_spec` model just above the table in `quat`, then measure."""
    data = mujoco.MjData(model)
    quat = np.asarray(quat, dtype=float) / np.linalg.norm(quat)
    data.qpos[3:7] = quat
    mujoco.mj_forward(model, data)
    data.qpos[2] = DROP_GAP - lowest_point(model, data)
    for _ in range(round(SETTLE_S / TIMESTEP)):
        mujoco.mj_step(model, data)
    pos0, quat0 = data.qpos[:3].copy(), data.qpos[3:7].copy()
    for _ in range(round(HOLD_S / TIMESTEP)):
        mujoco.mj_step(model, data)
    return SettleResult(
        quat=quat0,
        height=float(pos0[2]),
        tilt=angle_between(quat, quat0),
        moved=float(np.linalg.norm(data.qpos[:3] - pos0)),
        turned=angle_between(quat0, data.qpos[3:7]),
    )
