"""YCB download folders: `<id>/google_16k/textured.obj` (or tsdf, poisson), .mtl, texture."""

from __future__ import annotations

from functools import partial
from pathlib import Path

from asset_convert.errors import AssetConvertError
from asset_convert.objects.batch import Job, scale_key
from asset_convert.objects.mesh_io import load_mesh
from asset_convert.objects.prepared import PreparedObject
from asset_convert.objects.ycb_table import lookup, short_name

VARIANTS = ("google_16k", "tsdf", "poisson")  # preferred first
MESH_FILE = "textured.obj"


def mesh_file(object_dir: Path) -> Path | None:
    """The textured mesh of one YCB object folder, best variant first; None if it has none."""
    for variant in VARIANTS:
        path = object_dir / variant / MESH_FILE
        if path.is_file():
            return path
    return None


def object_dirs(src: Path) -> list[Path]:
    """SRC itself when it is one YCB object folder, else the object folders inside it."""
    src = Path(src)
    if not src.is_dir():
        raise AssetConvertError(
            f"{src}: no such folder; give a YCB object folder or a folder of them"
        )
    if mesh_file(src) is not None:
        return [src]
    found = sorted(d for d in src.iterdir() if d.is_dir() and mesh_file(d) is not None)
    if not found:
        raise AssetConvertError(
            f"{src}: no YCB objects found (expected <id>/{{{','.join(VARIANTS)}}}/{MESH_FILE})"
        )
    return found


def prepare(object_dir: Path, scale: float | None = None) -> PreparedObject:
    """Load one YCB object: textured scan (metres, or `scale`), mass and graspable configuration
    from `ycb_table` where the id is known."""
    path = mesh_file(object_dir)
    known = lookup(object_dir.name)
    return PreparedObject(
        name=short_name(object_dir.name),
        object_id=object_dir.name,
        source="scan",
        mesh=load_mesh(path, scale),
        mass=known.mass if known else None,
        origin=str(path),
        graspable_up=known.graspable_up if known else "z",
    )


def jobs(src: Path, scale: float | None = None) -> list[Job]:
    """One job per YCB object under `src`; the hash covers the mesh, its .mtl, its textures, a
    given scale and a graspable configuration other than as modelled."""
    found = []
    for object_dir in object_dirs(src):
        path = mesh_file(object_dir)
        files = sorted(p for p in path.parent.iterdir() if p.is_file())
        prep = partial(prepare, object_dir, scale)
        known = lookup(object_dir.name)
        up = f",up={known.graspable_up}" if known and known.graspable_up != "z" else ""
        found.append(Job(short_name(object_dir.name), tuple(files), prep, scale_key(scale) + up))
    return found
