"""Collision parts against the scan: parts, seconds, surface deviation (mm), concavity fill.

    python benchmarks/decomposition_fidelity.py [YCB_DIR] [--setting SPEC ...] [--only NAME ...]
    python benchmarks/decomposition_fidelity.py [YCB_DIR] --library LIB [LIB ...]

YCB_DIR defaults to ../shared/data/ycb next to the repository. Each setting SPEC is `old` (the
generic CollisionOptions(), which the YCB command used before), `scan` (SCAN_COLLISION, what
`asset-convert ycb` uses now), or NAME:FIELD=VALUE,... over the generic options, for example
`t3mm:threshold=0.003,in_metres=1,max_parts=16`; the default is `old scan`. Each scan is
decomposed as the pipeline does it (footprint-aligned, UV seams welded) and one line printed:

  parts      convex collision parts
  wall_s     CoACD wall seconds; cpu_s its CPU seconds (the fair figure on a shared machine)
  mean p99 max   distance (mm) of the parts' outer surface from the scan surface: 20 000 points
             spread over the parts by area, those inside or on another part dropped
  out        the largest of those distances where the parts lie outside the scan (bulge, mm)
  ml         the scan's usable concavities: the volume (ml) inside its convex hull, outside the
             scan and > 5 mm from its surface (room for a 10 mm fingertip), on a 2 mm grid
  fill       the fraction of that volume inside a part ("-": the scan has no such concavity)

--library measures libraries already converted (`asset-convert ycb ... --out LIB`) instead: the
parts as written, the scan moved into the object frame; the seconds are then blank (the CLI
prints each object's conversion time). See `collision_fidelity` in objects/decompose.py.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import fields, replace
from pathlib import Path

import numpy as np
import trimesh
from asset_convert.errors import AssetConvertError
from asset_convert.objects import ycb_source
from asset_convert.objects.decompose import (
    SCAN_COLLISION,
    CollisionOptions,
    Fidelity,
    collision_fidelity,
    decompose,
)
from asset_convert.objects.manifest import read_manifest
from asset_convert.objects.mesh_io import load_mesh
from asset_convert.objects.pipeline import footprint_yaw
from asset_convert.objects.volume import merged
from asset_convert.objects.ycb_table import short_name

DEFAULT_YCB = Path(__file__).resolve().parents[2] / "shared" / "data" / "ycb"
HEADER = ("object", "setting", "parts", "wall_s", "cpu_s", "mean", "p99", "max", "out", "ml")
ROW = "{:<16} {:<8} {:>5} {:>6} {:>6} {:>5} {:>5} {:>5} {:>5} {:>6} {:>5}"
FIELD_TYPES = {f.name: type(getattr(CollisionOptions(), f.name)) for f in fields(CollisionOptions)}


def parse_setting(text: str) -> tuple[str, CollisionOptions]:
    """`old`, `scan`, or NAME:FIELD=VALUE,... (fields of CollisionOptions over the generic ones)."""
    if text == "old":
        return text, CollisionOptions()
    if text == "scan":
        return text, SCAN_COLLISION
    name, _, body = text.partition(":")
    changes = {}
    for item in filter(None, body.split(",")):
        key, _, value = item.partition("=")
        if key not in FIELD_TYPES:
            raise SystemExit(
                f"{text}: no CollisionOptions field {key!r} ({', '.join(FIELD_TYPES)})"
            )
        kind = FIELD_TYPES[key]
        try:
            changes[key] = bool(int(value)) if kind is bool else kind(value)
        except ValueError:
            raise SystemExit(f"{text}: {key}={value!r} is not a {kind.__name__}") from None
    return name, replace(CollisionOptions(), **changes)


def scan_solid(object_dir: Path) -> trimesh.Trimesh:
    """The closed scan as the pipeline decomposes it (footprint-aligned, UV seams welded)."""
    visual = load_mesh(ycb_source.mesh_file(object_dir))
    visual.apply_transform(footprint_yaw(visual))
    return merged(visual)


def library_parts(
    object_dir: Path, library: Path
) -> tuple[trimesh.Trimesh, list[trimesh.Trimesh]] | None:
    """The scan in the object frame and the parts `library` holds for it; None if it has none."""
    entry = read_manifest(library).get(short_name(object_dir.name))
    if entry is None:
        return None
    folder = library / short_name(object_dir.name)
    parts = [
        trimesh.load(folder / f"collision_{k:03d}.obj", force="mesh") for k in range(entry["parts"])
    ]
    solid = merged(load_mesh(ycb_source.mesh_file(object_dir)))
    solid.apply_transform(np.asarray(entry["to_object_frame"]))
    return solid, parts


def row(label: str, setting: str, parts: int, seconds: tuple[str, str], fid: Fidelity) -> str:
    """One table line."""
    fill = "-" if fid.concavity_fill is None else f"{fid.concavity_fill:.2f}"
    deviation = (fid.deviation_mean_mm, fid.deviation_p99_mm, fid.deviation_max_mm)
    return ROW.format(
        label,
        setting,
        parts,
        *seconds,
        *(f"{d:.1f}" for d in deviation),
        f"{fid.bulge_max_mm:.1f}",
        f"{fid.concavity_ml:.1f}",
        fill,
    )


def main() -> None:
    """Measure every scan under each setting (or in each library); one line per object and run."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("ycb_dir", type=Path, nargs="?", default=DEFAULT_YCB)
    parser.add_argument("--setting", nargs="+", default=["old", "scan"])
    parser.add_argument("--library", nargs="+", type=Path, default=None)
    parser.add_argument("--only", nargs="+", default=None, help="measure these objects only")
    args = parser.parse_args()
    try:
        dirs = ycb_source.object_dirs(args.ycb_dir)
    except AssetConvertError as error:
        parser.error(str(error))
    if args.only:
        dirs = [d for d in dirs if any(name in d.name for name in args.only)]
    print(ROW.format(*HEADER, "fill"))
    if args.library:
        for k, library in enumerate(args.library):
            print(f"# lib{k}: {library}")
    else:
        settings = [parse_setting(s) for s in args.setting]
        for name, collision in settings:
            print(f"# {name}: {collision}")
    for object_dir in dirs:
        label = short_name(object_dir.name)
        if args.library:
            for k, library in enumerate(args.library):
                found = library_parts(object_dir, library)
                if found is not None:
                    fid = collision_fidelity(*found)
                    print(row(label, f"lib{k}", len(found[1]), ("", ""), fid), flush=True)
            continue
        solid = scan_solid(object_dir)
        for name, collision in settings:
            wall, cpu = time.perf_counter(), time.process_time()
            parts = decompose(solid, collision)
            seconds = (f"{time.perf_counter() - wall:.1f}", f"{time.process_time() - cpu:.1f}")
            fid = collision_fidelity(solid, parts)
            print(row(label, name, len(parts), seconds, fid), flush=True)


if __name__ == "__main__":
    main()
