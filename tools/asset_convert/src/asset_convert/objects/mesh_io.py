"""Read a mesh file into one trimesh, reject what cannot be an object, fix millimetre units."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import trimesh

from asset_convert.errors import AssetConvertError

MESH_SUFFIXES = (".obj", ".stl", ".ply", ".glb", ".gltf", ".off")
# a graspable object larger than this many metres must have been modelled in millimetres
MILLIMETRE_EXTENT = 3.0
MIN_EXTENT = 1e-4  # m: thinner than this in any direction counts as flat


def load_mesh(path: Path) -> trimesh.Trimesh:
    """Load `path` (obj, stl, ply, glb) keeping UVs and texture; raise on anything not a solid."""
    path = check_mesh_path(path)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            mesh = trimesh.load(path, force="mesh", process=False)
    except Exception as exc:  # trimesh raises many types on garbage input
        raise AssetConvertError(
            f"{path}: cannot be read as a mesh ({type(exc).__name__}: {exc}); check the file"
        ) from exc
    if not isinstance(mesh, trimesh.Trimesh):
        raise AssetConvertError(f"{path}: holds no triangle mesh; export the object as a mesh")
    check_solid(mesh, str(path))
    return to_metres(mesh, str(path))


def check_mesh_path(path: Path) -> Path:
    """`path` when it names an existing file with a mesh suffix, else a one-line error."""
    path = Path(path)
    if not path.is_file():
        raise AssetConvertError(
            f"{path}: no such mesh file; give the path of an .obj/.stl/.ply/.glb"
        )
    if path.suffix.lower() not in MESH_SUFFIXES:
        raise AssetConvertError(
            f"{path}: not a mesh file (suffix {path.suffix or 'none'}); "
            f"give one of {', '.join(MESH_SUFFIXES)}"
        )
    return path


def check_solid(mesh: trimesh.Trimesh, label: str) -> None:
    """Raise when `mesh` has no faces or no volume (flat, a line, a point)."""
    if len(mesh.faces) == 0 or len(mesh.vertices) < 4:
        raise AssetConvertError(
            f"{label}: the mesh is empty (no faces); give a mesh of a solid object"
        )
    extents = np.ptp(mesh.vertices, axis=0)
    if not np.all(np.isfinite(extents)) or extents.min() < MIN_EXTENT:
        raise AssetConvertError(
            f"{label}: the mesh has zero volume (extents {np.round(extents, 6).tolist()} m); "
            "give a mesh of a solid object"
        )


def to_metres(mesh: trimesh.Trimesh, label: str) -> trimesh.Trimesh:
    """Scale a mesh modelled in millimetres to metres (with a warning); metres pass unchanged."""
    extent = float(np.ptp(mesh.vertices, axis=0).max())
    if extent > MILLIMETRE_EXTENT:
        warnings.warn(
            f"{label}: {extent:.1f} units across, taken as millimetres and scaled by 0.001",
            stacklevel=2,
        )
        mesh.apply_scale(0.001)
    return mesh
