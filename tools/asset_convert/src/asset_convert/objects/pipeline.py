"""One object through the pipeline: align, decompose, mass, write MJCF, resting poses, commit."""

from __future__ import annotations

import shutil
from dataclasses import asdict
from pathlib import Path

import numpy as np
import trimesh

from asset_convert.atomic import temp_folder
from asset_convert.errors import AssetConvertError
from asset_convert.objects.decompose import decompose
from asset_convert.objects.inertia import MassProperties, mass_properties
from asset_convert.objects.manifest import commit
from asset_convert.objects.mesh_io import check_solid
from asset_convert.objects.mjcf import write_object_xml
from asset_convert.objects.obj_writer import write_obj
from asset_convert.objects.options import ConvertOptions
from asset_convert.objects.prepared import PreparedObject
from asset_convert.objects.record import write_readme
from asset_convert.objects.resting import resting_poses
from asset_convert.objects.texture import Surface, surface_of, write_png
from asset_convert.objects.volume import merged, object_volume, parts_volume

OBJECT_FILE = "object.xml"


def footprint_yaw(mesh: trimesh.Trimesh) -> np.ndarray:
    """A 4x4 rotation about z putting the smallest footprint rectangle's longer side along x."""
    transform_2d, _ = trimesh.bounds.oriented_bounds_2D(np.asarray(mesh.vertices)[:, :2])
    yaw = np.eye(4)
    yaw[:2, :2] = transform_2d[:2, :2]
    return yaw


def convert_object(
    prepared: PreparedObject, options: ConvertOptions, library: Path, source_hash: str
) -> dict:
    """Convert `prepared` into `library/<name>/` and its manifest entry; nothing left on failure."""
    check_solid(prepared.mesh, prepared.origin or prepared.name)
    library = Path(library)
    folder = temp_folder(library, prepared.name)
    try:
        entry = _build(prepared, options, folder)
        entry.update(
            source_hash=source_hash,
            options_hash=options.digest(),
            mjcf=f"{prepared.name}/{OBJECT_FILE}",
        )
        commit(library, prepared.name, folder, entry)
    except BaseException:
        shutil.rmtree(folder, ignore_errors=True)
        raise
    return entry


def _build(prepared: PreparedObject, options: ConvertOptions, folder: Path) -> dict:
    """Write the object's files into `folder` and return its manifest entry (without hashes)."""
    label = prepared.origin or prepared.name
    visual = prepared.mesh.copy()
    to_object = footprint_yaw(visual)
    visual.apply_transform(to_object)
    solid = merged(visual)
    if prepared.parts is not None and not options.recompute_collision:
        parts = [p.copy().apply_transform(to_object) for p in prepared.parts]
    else:
        parts = decompose(solid, options.collision)
    volume = object_volume(solid)
    if volume <= 0 or not parts:
        raise AssetConvertError(f"{label}: the mesh encloses no volume; give a closed solid mesh")
    mass = prepared.mass if prepared.mass is not None else options.density * volume
    inertial = mass_properties([solid] if solid.is_watertight else parts, mass)

    # the body frame: footprint-aligned, origin at the centre of mass
    centre = trimesh.transformations.translation_matrix(-inertial.com)
    to_object = centre @ to_object
    for mesh in (visual, *parts):
        mesh.apply_transform(centre)
    surface = surface_of(visual, prepared.rgba)
    _write_files(folder, prepared.name, visual, surface, parts, inertial.mass, inertial.inertia)

    poses = resting_poses(
        folder / OBJECT_FILE, parts, options.max_resting_poses, prepared.graspable_up
    )
    if not poses:
        raise AssetConvertError(
            f"{label}: no resting pose stays put when dropped; check the mesh's scale and shape"
        )
    entry = {
        "name": prepared.name,
        "id": prepared.object_id,
        "source": prepared.source,
        "origin": prepared.origin,
        "parts": len(parts),
        "mass": mass,
        "dimensions": np.ptp(visual.vertices, axis=0).tolist(),
        "volume": volume,
        "collision_volume": parts_volume(parts),
        "watertight": bool(solid.is_watertight),
        "textured": surface.image is not None,
        "resting_poses": [asdict(p) for p in poses],
        "to_object_frame": to_object.tolist(),
        "options": asdict(options),
    }
    write_readme(folder / "README.md", entry)
    return entry


def _write_files(
    folder: Path,
    name: str,
    visual: trimesh.Trimesh,
    surface: Surface,
    parts: list[trimesh.Trimesh],
    mass: float,
    inertia: np.ndarray,
) -> None:
    """Write visual mesh, texture, collision meshes and object.xml (origin at the mass centre)."""
    write_obj(folder / "visual.obj", visual.vertices, visual.faces, surface.uv)
    if surface.image is not None:
        write_png(surface.image, folder / "texture.png")
    collision_files = [f"collision_{k:03d}.obj" for k in range(len(parts))]
    for file, part in zip(collision_files, parts, strict=True):
        write_obj(folder / file, part.vertices, part.faces)
    volumes = np.array([abs(p.volume) for p in parts])
    write_object_xml(
        folder / OBJECT_FILE,
        name=name,
        visual_file="visual.obj",
        texture_file="texture.png" if surface.image is not None else None,
        rgba=surface.rgba,
        collision_files=collision_files,
        part_masses=list(mass * volumes / volumes.sum()),
        inertial=MassProperties(mass=mass, com=np.zeros(3), inertia=inertia),
    )
