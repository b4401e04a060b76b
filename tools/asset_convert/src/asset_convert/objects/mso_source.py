"""MuJoCo Scanned Objects folders: `models/<name>/model.obj` + texture + `model_collision_*.obj`."""

from __future__ import annotations

from functools import partial
from pathlib import Path

from asset_convert.errors import AssetConvertError
from asset_convert.objects.batch import Job, scale_key
from asset_convert.objects.mesh_io import in_metres, metres_per_unit, read_mesh
from asset_convert.objects.prepared import PreparedObject

MESH_FILE = "model.obj"
COLLISION_GLOB = "model_collision_*.obj"


def object_dirs(src: Path) -> list[Path]:
    """SRC when it is one MSO model folder, else the model folders in SRC or in SRC/models."""
    src = Path(src)
    if not src.is_dir():
        raise AssetConvertError(f"{src}: no such folder; give an MSO `models` folder or one model")
    if (src / MESH_FILE).is_file():
        return [src]
    root = src / "models" if (src / "models").is_dir() else src
    found = sorted(d for d in root.iterdir() if d.is_dir() and (d / MESH_FILE).is_file())
    if not found:
        raise AssetConvertError(f"{src}: no MSO objects found (expected models/<name>/{MESH_FILE})")
    return found


def prepare(object_dir: Path, scale: float | None = None) -> PreparedObject:
    """Load one MSO model with its existing convex collision parts (reused unless recomputed),
    the parts in the model's units (judged from the model, or `scale`)."""
    path = object_dir / MESH_FILE
    mesh = read_mesh(path)
    factor = metres_per_unit(mesh, str(path)) if scale is None else scale
    given = sorted(object_dir.glob(COLLISION_GLOB))
    parts = [in_metres(read_mesh(p), factor, str(p)) for p in given]
    return PreparedObject(
        name=object_dir.name,
        object_id=object_dir.name,
        source="mso",
        mesh=in_metres(mesh, factor, str(path)),
        parts=[p.convex_hull for p in parts] or None,
        origin=str(path),
    )


def jobs(src: Path, scale: float | None = None) -> list[Job]:
    """One job per MSO model under `src`; the hash covers every file of the model folder and a
    given scale."""
    return [
        Job(
            d.name,
            tuple(sorted(p for p in d.iterdir() if p.is_file())),
            partial(prepare, d, scale),
            key=scale_key(scale),
        )
        for d in object_dirs(src)
    ]
