"""The robot at the table: MjSpec builders for the scene and for adding an object to it."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from icub_grasp_env.errors import ModelBuildError
from icub_grasp_env.robot.cache import robot_mjcf_path
from icub_grasp_env.robot.physics import STATIC_CONAFFINITY, STATIC_CONTYPE, set_contact_params
from icub_grasp_env.robot.spec_tables import OBJECT_AREA, TABLE_HALF_SIZE, TABLE_POS, TABLE_TOP_Z

OBJECT_BODY = "object"
OBJECT_JOINT = "object_freejoint"
OVERVIEW_EYE = (-0.75, 0.85, 1.4)
OVERVIEW_TARGET = (-0.2, 0.1, 1.08)
TABLE_FRICTION = 0.5
"""Table friction: object-table friction is the larger of the two geoms', so the objects' 0.5."""


def robot_spec() -> mujoco.MjSpec:
    """A fresh MjSpec of the robot-only model (iCub body + articulated right hand)."""
    return mujoco.MjSpec.from_file(str(robot_mjcf_path()))


def _add_static_box(spec: mujoco.MjSpec, name: str, pos, half_size, rgba) -> None:
    """A box fixed in the world that touches the hand and the object."""
    geom = spec.worldbody.add_geom(
        name=name,
        type=mujoco.mjtGeom.mjGEOM_BOX,
        pos=list(pos),
        size=list(half_size),
        rgba=list(rgba),
        friction=[TABLE_FRICTION, 0.005, 0.0001],
        contype=STATIC_CONTYPE,
        conaffinity=STATIC_CONAFFINITY,
    )
    set_contact_params(geom)


def scene_spec() -> mujoco.MjSpec:
    """Robot + table (geom `table`, top at z = 0.95) + floor + lights + an overview camera."""
    spec = robot_spec()
    spec.modelname = "icub_grasp_scene"
    _add_static_box(spec, "table", TABLE_POS, TABLE_HALF_SIZE, (0.55, 0.42, 0.3, 1.0))
    spec.worldbody.add_geom(
        name="floor",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[3.0, 3.0, 0.05],
        rgba=[0.75, 0.75, 0.78, 1.0],
        contype=STATIC_CONTYPE,
        conaffinity=STATIC_CONAFFINITY,
    )
    spec.worldbody.add_light(name="key_light", pos=[-0.6, 0.6, 2.6], dir=[0.2, -0.2, -1.0])
    spec.worldbody.add_light(
        name="fill_light", pos=[0.8, -0.8, 2.2], dir=[-0.3, 0.3, -1.0], diffuse=[0.4, 0.4, 0.4]
    )
    spec.worldbody.add_camera(
        name="overview", pos=list(OVERVIEW_EYE), xyaxes=_look_at_axes(OVERVIEW_EYE, OVERVIEW_TARGET)
    )
    return spec


def _look_at_axes(eye, target) -> list[float]:
    """Camera xyaxes (MuJoCo convention) for a camera at `eye` looking at `target`, z up."""
    forward = np.asarray(target, float) - np.asarray(eye, float)
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    return [*right, *up]


def object_area_centre() -> tuple[float, float, float]:
    """Centre of the object placement area on the table top (world frame, m)."""
    (x0, x1), (y0, y1) = OBJECT_AREA["x"], OBJECT_AREA["y"]
    return ((x0 + x1) / 2, (y0 + y1) / 2, TABLE_TOP_Z)


def add_object(spec: mujoco.MjSpec, object_mjcf_path: str | Path, pos, quat=(1, 0, 0, 0)) -> None:
    """Attach the body `object` of an object MJCF to the world with a free joint at (pos, quat).

    The object's assets and other elements get the prefix `object/`; the body keeps the name
    `object` and its free joint is `object_freejoint`. Its colliding geoms get the scene's contact
    stiffness (`set_contact_params`), as the hand's and the table's.
    """
    path = Path(object_mjcf_path)
    if not path.is_file():
        raise ModelBuildError(f"object MJCF {path} not found; give the path of an object.xml")
    child = mujoco.MjSpec.from_file(str(path))
    if child.body(OBJECT_BODY) is None:
        raise ModelBuildError(
            f"{path} has no body named {OBJECT_BODY!r}; convert it with asset-convert"
        )
    frame = spec.worldbody.add_frame(pos=list(pos), quat=list(quat))
    body = frame.attach_body(child.body(OBJECT_BODY), "object/", "")
    body.name = OBJECT_BODY
    body.add_freejoint(name=OBJECT_JOINT)
    for geom in body.geoms:
        if geom.contype or geom.conaffinity:
            set_contact_params(geom)
