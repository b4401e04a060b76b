"""An object given as a path to its own MJCF file (source "file")."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from icub_grasp_env.errors import ObjectLibraryError, UnknownObjectError
from icub_grasp_env.objects.asset import ObjectAsset

IDENTITY = np.array([1.0, 0.0, 0.0, 0.0])


def collision_bounds(model: mujoco.MjModel, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
    """World lower and upper corners of the colliding geoms' boxes of all non-world bodies."""
    corners = []
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    for g in range(model.ngeom):
        if model.geom_bodyid[g] == 0 or (model.geom_contype[g] | model.geom_conaffinity[g]) == 0:
            continue
        centre, half = model.geom_aabb[g, :3], model.geom_aabb[g, 3:]
        local = centre + signs * half
        corners.append(data.geom_xpos[g] + local @ data.geom_xmat[g].reshape(3, 3).T)
    if not corners:
        raise ObjectLibraryError("the object has no colliding geom; give geoms contype/conaffinity")
    points = np.vstack(corners)
    return points.min(axis=0), points.max(axis=0)


def file_asset(path: Path) -> ObjectAsset:
    """Read an object MJCF: it must hold a body `object`; mass and size come from the compile."""
    path = Path(path).expanduser()
    if not path.is_file():
        raise UnknownObjectError(f"{path}: no such object MJCF file; give an existing .xml path")
    try:
        spec = mujoco.MjSpec.from_file(str(path))
        if spec.body("object") is None:
            raise ObjectLibraryError(f"{path}: has no body named 'object'; name the object body so")
        model = spec.compile()
    except ValueError as exc:
        raise ObjectLibraryError(
            f"{path}: does not compile in MuJoCo ({exc}); fix the file"
        ) from exc
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    body = model.body("object").id
    lower, upper = collision_bounds(model, data)
    return ObjectAsset(
        name=path.stem if path.stem != "object" else path.parent.name,
        mjcf_path=path.resolve(),
        mass=float(model.body_subtreemass[body]),
        size=upper - lower,
        resting_poses=[IDENTITY.copy()],
        source="file",
        object_id=str(path),
        resting_heights=[float(data.xpos[body][2] - lower[2])],
    )
