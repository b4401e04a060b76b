"""A single mesh file (obj, stl, ply, glb) as one named object."""

from __future__ import annotations

import re
from functools import partial
from pathlib import Path

from asset_convert.errors import AssetConvertError
from asset_convert.objects.batch import Job, scale_key
from asset_convert.objects.mesh_io import check_mesh_path, load_mesh
from asset_convert.objects.prepared import PreparedObject

NAME_PATTERN = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_\-]*$")
MATERIAL_GLOBS = ("*.mtl", "*.png", "*.jpg", "*.jpeg")  # files an OBJ may pull in beside it


def check_name(name: str) -> str:
    """An object name usable as a folder and MJCF name, else a one-line error."""
    if not NAME_PATTERN.match(name):
        raise AssetConvertError(
            f"object name {name!r} is not allowed; use letters, digits, '_' and '-' only"
        )
    return name


def prepare(path: Path, name: str, mass: float | None, scale: float | None) -> PreparedObject:
    """Load the mesh file in metres (units judged, or `scale`) with an optional known mass."""
    mesh = load_mesh(path, scale)
    return PreparedObject(
        name=name, object_id=name, source="mesh", mesh=mesh, mass=mass, origin=str(path)
    )


def jobs(path: Path, name: str, mass: float | None, scale: float | None = None) -> list[Job]:
    """The one job of `path`; the hash covers the mesh, an OBJ's material files, the mass and a
    given scale."""
    path = check_mesh_path(path)
    files = [path]
    if path.suffix.lower() == ".obj":
        files += sorted(p for pattern in MATERIAL_GLOBS for p in path.parent.glob(pattern))
    if mass is not None and mass <= 0:
        raise AssetConvertError(f"--mass {mass}: must be positive (kg)")
    key = f"mass={mass}" + scale_key(scale)
    job = Job(check_name(name), tuple(files), partial(prepare, path, name, mass, scale), key=key)
    return [job]
