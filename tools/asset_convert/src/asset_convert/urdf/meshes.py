"""Mesh assets of a URDF: loaded with trimesh, scaled, cleaned, shared, decimated, written."""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh
from tqdm import tqdm

from asset_convert.errors import AssetConvertError
from asset_convert.urdf.decimation import decimate, face_budget
from asset_convert.urdf.packages import PackageResolver

FLAT_TOLERANCE = 1e-9  # relative thickness below which a mesh counts as flat


@dataclass
class MeshAsset:
    """One mesh file at one scale, as written to `assets/<name>.stl`."""

    name: str
    source: Path
    scale: tuple[float, float, float]
    mesh: trimesh.Trimesh | None = None
    faces_in: int = 0

    @property
    def faces_out(self) -> int:
        """Faces of the mesh as written (0 when it was empty and skipped)."""
        return 0 if self.mesh is None else len(self.mesh.faces)

    @property
    def flat(self) -> bool:
        """True when the vertices are (nearly) coplanar: no volume, no convex hull."""
        if self.mesh is None or len(self.mesh.vertices) < 4:
            return True
        centred = self.mesh.vertices - self.mesh.vertices.mean(axis=0)
        singular = np.linalg.svd(centred, compute_uv=False)
        return bool(singular[-1] <= FLAT_TOLERANCE * max(singular[0], 1e-300))


def _clean(mesh: trimesh.Trimesh) -> trimesh.Trimesh:
    """`mesh` without duplicate vertices, degenerate or repeated faces, or unused vertices."""
    mesh.merge_vertices()
    mesh.update_faces(mesh.nondegenerate_faces())
    mesh.update_faces(mesh.unique_faces())
    mesh.remove_unreferenced_vertices()
    return mesh


def load_mesh(path: Path, scale: tuple[float, float, float]) -> trimesh.Trimesh:
    """The triangles of an STL/DAE/OBJ file (scenes flattened), `scale` applied, cleaned."""
    try:
        loaded = trimesh.load(str(path), force="mesh", process=False)
    except Exception as exc:  # trimesh raises many types for unreadable files
        raise AssetConvertError(f"cannot read mesh {path}: {exc}; check the file") from exc
    if not isinstance(loaded, trimesh.Trimesh):
        raise AssetConvertError(f"cannot read mesh {path}: no triangles in it; check the file")
    faces = loaded.faces if np.prod(scale) > 0 else loaded.faces[:, ::-1]  # mirrored: keep winding
    mesh = trimesh.Trimesh(loaded.vertices * np.asarray(scale), faces, process=False)
    return _clean(mesh)


class MeshLibrary:
    """The set of distinct (file, scale) meshes of a robot, named after their files."""

    def __init__(self, resolver: PackageResolver):
        """Meshes are located through `resolver`."""
        self.resolver = resolver
        self.assets: dict[tuple[Path, tuple[float, float, float]], MeshAsset] = {}

    def add(self, uri: str, scale: np.ndarray | float | None) -> MeshAsset:
        """The asset of `uri` at `scale`, registered on first use; raises if the file is missing."""
        path = self.resolver.resolve(uri).resolve()
        factors = np.broadcast_to(np.asarray(1.0 if scale is None else scale, dtype=float), 3)
        key = (path, tuple(float(s) for s in factors))
        if key not in self.assets:
            stem = re.sub(r"[^A-Za-z0-9_-]+", "_", path.stem)
            taken = {asset.name for asset in self.assets.values()}
            name, n = stem, 1
            while name in taken:
                n += 1
                name = f"{stem}_{n}"
            self.assets[key] = MeshAsset(name, path, key[1])
        return self.assets[key]

    def load(self, progress: bool = False) -> list[str]:
        """Read every mesh; returns warnings for meshes left empty after cleaning."""
        warnings = []
        for asset in tqdm(self.assets.values(), desc="meshes", unit="mesh", disable=not progress):
            mesh = load_mesh(asset.source, asset.scale)
            asset.faces_in = len(mesh.faces)
            if asset.faces_in == 0:
                warnings.append(f"mesh {asset.source.name}: no valid triangles; its geoms skipped")
                continue
            asset.mesh = mesh
        return warnings

    def decimate(self, max_faces: int, progress: bool = False) -> None:
        """Simplify the meshes so that together they hold about `max_faces` faces."""
        assets = [asset for asset in self.assets.values() if asset.mesh is not None]
        targets = face_budget([asset.faces_out for asset in assets], max_faces)
        pairs = tqdm(
            zip(assets, targets, strict=True),
            total=len(assets),
            desc="decimate",
            disable=not progress,
        )
        for asset, target in pairs:
            asset.mesh = _clean(decimate(asset.mesh, target))

    def write(self, folder: Path) -> None:
        """Write each non-empty mesh as binary STL into `folder`."""
        folder.mkdir(parents=True, exist_ok=True)
        for asset in self.assets.values():
            if asset.mesh is not None:
                asset.mesh.export(folder / f"{asset.name}.stl", file_type="stl")
