"""Watertight meshes of simple graspable shapes (metres, z up): proxies, procedural objects."""

from __future__ import annotations

import numpy as np
import trimesh

SECTIONS = 48  # facets around round shapes


def box(x: float, y: float, z: float) -> trimesh.Trimesh:
    """A box of full sizes x, y, z."""
    return trimesh.creation.box((x, y, z))


def rounded_box(x: float, y: float, z: float, radius: float) -> trimesh.Trimesh:
    """A box of full sizes x, y, z, edges rounded to `radius` (hull of corner spheres)."""
    sphere = trimesh.creation.icosphere(subdivisions=2, radius=radius)
    inner = np.array([x, y, z]) / 2 - radius
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * inner
    points = (corners[:, None, :] + sphere.vertices[None]).reshape(-1, 3)
    return trimesh.convex.convex_hull(points)


def _scaled_xy(mesh: trimesh.Trimesh, x: float, y: float) -> trimesh.Trimesh:
    """Scale a unit-diameter round mesh to footprint x by y."""
    mesh.apply_scale([x, y, 1.0])
    return mesh


def cylinder(x: float, y: float, height: float, sections: int = SECTIONS) -> trimesh.Trimesh:
    """An upright (elliptic) cylinder, or a prism for few `sections`, of footprint x by y."""
    return _scaled_xy(trimesh.creation.cylinder(radius=0.5, height=height, sections=sections), x, y)


def revolved(profile: list[tuple[float, float]], x: float, y: float) -> trimesh.Trimesh:
    """A solid of revolution of a unit-diameter (radius, z) profile, scaled to x by y."""
    points = [(0.0, profile[0][1]), *profile, (0.0, profile[-1][1])]
    mesh = trimesh.creation.revolve(np.array(points), sections=SECTIONS)
    mesh.merge_vertices()
    trimesh.repair.fix_normals(mesh)
    return _scaled_xy(mesh, x, y)


def bottle(x: float, y: float, height: float, neck: float = 0.35) -> trimesh.Trimesh:
    """A bottle: body, rounded shoulder, neck of relative radius `neck`, footprint x by y."""
    r, n = 0.5, 0.5 * neck
    profile = [
        (r * 0.95, 0.0),
        (r, 0.02 * height),
        (r, 0.62 * height),
        (0.5 * (r + n), 0.76 * height),
        (n, 0.84 * height),
        (n, height),
    ]
    return revolved(profile, x, y)


def frustum(x: float, y: float, height: float, top: float) -> trimesh.Trimesh:
    """A truncated cone whose top diameter is `top` times the base's, footprint x by y."""
    return revolved([(0.5, 0.0), (0.5 * top, height)], x, y)


def ellipsoid(x: float, y: float, z: float) -> trimesh.Trimesh:
    """An ellipsoid of full axes x, y, z."""
    mesh = trimesh.creation.icosphere(subdivisions=3, radius=0.5)
    mesh.apply_scale([x, y, z])
    return mesh


def capsule(diameter: float, length: float) -> trimesh.Trimesh:
    """A capsule lying along x: total length `length`, diameter `diameter`."""
    mesh = trimesh.creation.capsule(height=length - diameter, radius=diameter / 2, count=[16, 16])
    mesh.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [0, 1, 0]))
    return mesh


def union(*parts: trimesh.Trimesh) -> trimesh.Trimesh:
    """The boolean union of overlapping watertight parts (one non-convex watertight mesh)."""
    return trimesh.boolean.union(list(parts), engine="manifold")


def placed(
    mesh: trimesh.Trimesh, x: float = 0.0, y: float = 0.0, z: float = 0.0
) -> trimesh.Trimesh:
    """`mesh` moved by (x, y, z)."""
    mesh.apply_translation([x, y, z])
    return mesh


def l_shape(x: float, y: float, z: float, arm: float) -> trimesh.Trimesh:
    """An L in the x-y plane: footprint x by y, thickness z, arm width `arm`."""
    return union(
        placed(box(x, arm, z), y=-(y - arm) / 2),
        placed(box(arm, y, z), x=-(x - arm) / 2),
    )


def t_shape(x: float, y: float, z: float, arm: float) -> trimesh.Trimesh:
    """A T in the x-y plane: bar x long at the top, stem down to y, thickness z, arm width `arm`."""
    return union(
        placed(box(x, arm, z), y=(y - arm) / 2),
        placed(box(arm, y, z)),
    )


def drill(x: float, y: float, z: float) -> trimesh.Trimesh:
    """A power drill lying on its side, x by y by z: the handle along x from the battery (-x) to
    the barrel, which lies along y (as in the YCB scan, whose handle side is the longer)."""
    barrel = placed(capsule(z, y), y=(x - z) / 2)
    battery = placed(box(0.45 * y, 0.25 * x, z), x=-0.12 * y, y=-0.375 * x)
    handle = placed(box(0.24 * y, 0.75 * x, 0.75 * z), x=-0.12 * y, y=-0.05 * x)
    shape = union(barrel, battery, handle)  # built with the barrel along x, then turned
    return shape.apply_transform(trimesh.transformations.rotation_matrix(-np.pi / 2, [0, 0, 1]))
