"""Read a mesh file into one trimesh, reject what cannot be an object, judge its units."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import trimesh

from asset_convert.errors import AssetConvertError

MESH_SUFFIXES = (".obj", ".stl", ".ply", ".glb", ".gltf", ".off")
# m: the longest side of a graspable object, a centimetre to decimetres (the paper's seven are
# 10-25 cm); a mesh's units are the ones of UNITS that bring it into this range
OBJECT_SIZE = (0.01, 0.6)
UNITS = {"metres": 1.0, "centimetres": 0.01, "millimetres": 0.001}  # metres per unit
MIN_EXTENT = 1e-4  # m: thinner than this in any direction counts as flat
MIN_FACES = 4  # the fewest triangles that close a volume (a tetrahedron)


def load_mesh(path: Path, scale: float | None = None) -> trimesh.Trimesh:
    """Load `path` (obj, stl, ply, glb) in metres, keeping UVs and texture; raise on anything not
    a solid. `scale` (metres per unit) overrides the units judged from the mesh's size."""
    mesh = read_mesh(path)
    return in_metres(mesh, metres_per_unit(mesh, str(path)) if scale is None else scale, str(path))


def read_mesh(path: Path) -> trimesh.Trimesh:
    """The mesh of `path` in its own units, refused when unreadable, non-finite or degenerate."""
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
    if len(mesh.vertices) == 0 and _has_content(path):
        kind = path.suffix.upper()[1:]
        raise AssetConvertError(
            f"{path}: cannot be read as a mesh: nothing in its {path.stat().st_size} bytes parses "
            f"as {kind} vertices or faces (corrupt, or no {kind} file); re-export the object"
        )
    check_triangles(mesh, str(path))
    return mesh


def _has_content(path: Path) -> bool:
    """True when the file holds more than blank lines and `#` comments (binary data included)."""
    text = path.read_bytes().decode("utf-8", errors="replace")
    return any(line.strip() and not line.lstrip().startswith("#") for line in text.splitlines())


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


def check_triangles(mesh: trimesh.Trimesh, label: str) -> None:
    """Raise when `mesh` is empty, has a non-finite vertex, or too few faces to close a volume."""
    if len(mesh.faces) == 0:
        n = len(mesh.vertices)
        what = f"a point cloud ({n} vertices, no faces)" if n else "empty (no faces)"
        raise AssetConvertError(f"{label}: the mesh is {what}; give a mesh of a solid object")
    bad = ~np.isfinite(mesh.vertices).all(axis=1)
    if bad.any():
        raise AssetConvertError(
            f"{label}: {int(bad.sum())} of {len(mesh.vertices)} vertices have non-finite "
            f"coordinates (NaN or inf, the first at index {int(np.argmax(bad))}); "
            "repair or re-export the mesh"
        )
    if len(mesh.faces) < MIN_FACES:
        plural = "" if len(mesh.faces) == 1 else "s"
        raise AssetConvertError(
            f"{label}: the mesh is degenerate ({len(mesh.faces)} triangle{plural}; a closed "
            f"solid needs at least {MIN_FACES}); give a mesh of a solid object"
        )


def check_solid(mesh: trimesh.Trimesh, label: str) -> None:
    """Raise when `mesh` (metres) is no solid: the checks of `check_triangles`, or flat."""
    check_triangles(mesh, label)
    extents = np.ptp(mesh.vertices, axis=0)
    if extents.min() < MIN_EXTENT:
        raise AssetConvertError(
            f"{label}: the mesh has zero volume (extents {np.round(extents, 6).tolist()} m); "
            "give a mesh of a solid object"
        )


def metres_per_unit(mesh: trimesh.Trimesh, label: str) -> float:
    """The one unit of UNITS that makes `mesh` an object of OBJECT_SIZE (with a warning unless
    metres); no fitting unit, or two (e.g. 30 units: 30 cm or 3 cm), is an error asking for
    --scale, rather than a guess that would store an 80 m object or a 3 mm one."""
    extent = float(np.ptp(mesh.vertices, axis=0).max())
    low, high = OBJECT_SIZE
    fits = {unit: f for unit, f in UNITS.items() if low <= extent * f <= high}
    if len(fits) == 1:
        ((unit, factor),) = fits.items()
        if factor != 1.0:
            warnings.warn(
                f"{label}: {extent:.4g} units across, taken as {unit} and scaled by {factor:g} "
                "(--scale sets the unit)",
                stacklevel=2,
            )
        return factor
    if fits:
        options = " or ".join(f"--scale {f:g} ({u}: {extent * f:.3g} m)" for u, f in fits.items())
        raise AssetConvertError(
            f"{label}: {extent:.6g} units across is ambiguous; give its unit: {options}"
        )
    raise AssetConvertError(
        f"{label}: {extent:.6g} units across is no graspable object ({low * 100:g}-"
        f"{high * 100:g} cm) in metres, centimetres or millimetres; give its unit with --scale "
        "(metres per unit, e.g. --scale 0.001 for millimetres)"
    )


def in_metres(mesh: trimesh.Trimesh, factor: float, label: str) -> trimesh.Trimesh:
    """`mesh` scaled by `factor` (metres per unit), checked to be a solid in metres."""
    if factor != 1.0:
        mesh.apply_scale(factor)
    check_solid(mesh, label)
    return mesh
