"""`convert_urdf`: one URDF file to a self-contained MuJoCo model folder."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import mujoco

from asset_convert.errors import AssetConvertError
from asset_convert.urdf.meshes import MeshLibrary
from asset_convert.urdf.mjcf import SpecBuilder
from asset_convert.urdf.output import check_destination, staged_folder
from asset_convert.urdf.packages import PackageResolver
from asset_convert.urdf.precision import precise_xml
from asset_convert.urdf.provenance import describe_source, license_file, readme
from asset_convert.urdf.source import load_urdf
from asset_convert.urdf.tree import TreePlan, plan_bodies

MJCF_NAME = "robot.xml"


@dataclass
class UrdfConversion:
    """What a conversion produced: the model file, its folder, and what happened on the way.

    Face counts are over the distinct mesh assets (one file at one scale counts once, even when
    a visual and a collision geom share it), before (`in`) and after (`out`) decimation.
    """

    mjcf_path: Path
    out_dir: Path
    warnings: list[str]
    num_faces_in: int
    num_faces_out: int
    joints: list[str]
    bodies: list[str] = field(default_factory=list)
    sites: list[str] = field(default_factory=list)
    welded: list[str] = field(default_factory=list)
    dropped: list[str] = field(default_factory=list)


def _register_meshes(plan: TreePlan, meshes: MeshLibrary) -> None:
    """Register every mesh of the kept links (raises naming the first one that is missing)."""
    for body in plan.bodies:
        for placement in body.links:
            for element in [*placement.link.visuals, *placement.link.collisions]:
                if element.geometry is not None and element.geometry.mesh is not None:
                    meshes.add(element.geometry.mesh.filename, element.geometry.mesh.scale)


def _write_model(spec: mujoco.MjSpec, folder: Path) -> mujoco.MjModel:
    """Write `folder/robot.xml` and load it back, so that what is on disk is known to compile."""
    spec.modelfiledir = str(folder)
    try:
        (folder / MJCF_NAME).write_text(precise_xml(spec))
        return mujoco.MjModel.from_xml_path(str(folder / MJCF_NAME))
    except ValueError as exc:
        reason = str(exc).strip().splitlines()[0]
        raise AssetConvertError(f"MuJoCo rejected the converted model: {reason}") from exc


def convert_urdf(
    urdf_path: str | Path,
    out_dir: str | Path,
    *,
    weld: Iterable[str] = (),
    drop: Iterable[str] = (),
    fixed_root: bool = True,
    max_faces: int | None = None,
    package_dirs: Mapping[str, str | Path] | None = None,
    sites_for_fixed_frames: bool = True,
    overwrite: bool = False,
    progress: bool = False,
) -> UrdfConversion:
    """Convert `urdf_path` into `out_dir` (robot.xml, assets/, README.md, LICENSE).

    `weld` joints become rigid, `drop` joints lose their child subtree, `max_faces` caps the total
    mesh faces, `package_dirs` maps package names to folders for `package://` URIs, `progress`
    shows tqdm bars. Every error raises AssetConvertError with a one-line message and leaves no
    output folder behind (the folder is built next to `out_dir` and renamed at the end).
    """
    urdf_path, out_dir = Path(urdf_path), Path(out_dir)
    if max_faces is not None and max_faces < 1:
        raise AssetConvertError(f"max_faces must be a positive face count, got {max_faces}")
    check_destination(out_dir, overwrite)
    robot = load_urdf(urdf_path)
    plan = plan_bodies(robot, weld, drop)
    resolver = PackageResolver(urdf_path, package_dirs)
    meshes = MeshLibrary(resolver)
    _register_meshes(plan, meshes)
    warnings = meshes.load(progress)
    faces_in = sum(asset.faces_in for asset in meshes.assets.values())
    if max_faces is not None:
        meshes.decimate(max_faces, progress)
    faces_out = sum(asset.faces_out for asset in meshes.assets.values())
    builder = SpecBuilder(robot, meshes)
    spec = builder.build(plan, fixed_root=fixed_root, sites=sites_for_fixed_frames)
    warnings += builder.warnings
    source = describe_source(urdf_path, list(resolver.used.values()))
    options = {
        "weld": plan.welded or "none",
        "drop": plan.dropped or "none",
        "fixed_root": fixed_root,
        "max_faces": max_faces or "no decimation",
        "package_dirs": dict(package_dirs or {}) or "default search",
        "sites_for_fixed_frames": sites_for_fixed_frames,
    }

    with staged_folder(out_dir, overwrite) as stage:
        meshes.write(stage / "assets")
        model = _write_model(spec, stage)
        facts = {
            "model": spec.modelname,
            "bodies": model.nbody - 1,
            "joints": model.njnt,
            "sites": model.nsite,
            "meshes": model.nmesh,
            "mesh faces in": faces_in,
            "mesh faces out": faces_out,
            "links dropped": len(plan.dropped_links),
        }
        (stage / "README.md").write_text(readme(source, options, facts, warnings))
        license_text = license_file(source)
        if license_text is not None:
            (stage / "LICENSE").write_text(license_text)

    return UrdfConversion(
        mjcf_path=out_dir / MJCF_NAME,
        out_dir=out_dir,
        warnings=warnings,
        num_faces_in=faces_in,
        num_faces_out=faces_out,
        joints=[model.joint(i).name for i in range(model.njnt)],
        bodies=[model.body(i).name for i in range(1, model.nbody)],
        sites=[model.site(i).name for i in range(model.nsite)],
        welded=plan.welded,
        dropped=plan.dropped,
    )
