"""asset-convert mesh / mso: the library, re-conversion no-op, concurrent writers, units, MSO."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh
from asset_convert.cli import main as asset_convert
from asset_convert.objects.manifest import read_manifest
from asset_convert.objects.options import ConvertOptions
from asset_convert.objects.pipeline import convert_object
from asset_convert.objects.prepared import PreparedObject
from PIL import Image


def write_box(path: Path, extents: tuple[float, float, float]) -> Path:
    """A box mesh file at `path` (format from the suffix)."""
    trimesh.creation.box(extents).export(path)
    return path


def convert(*args: str) -> int:
    """Run the CLI in this process."""
    return asset_convert([str(a) for a in args])


def test_mesh_conversion_writes_library_entry(tmp_path: Path) -> None:
    """A converted mesh gets a folder with object.xml and a manifest entry with its facts."""
    mesh = write_box(tmp_path / "block.stl", (0.06, 0.04, 0.1))
    library = tmp_path / "lib"
    assert convert("mesh", mesh, "--name", "block", "--mass", "0.3", "--out", library) == 0
    entry = read_manifest(library)["block"]
    assert (library / entry["mjcf"]).is_file()
    assert entry["mass"] == 0.3 and entry["parts"] == 1 and entry["source"] == "mesh"
    assert sorted(entry["dimensions"]) == pytest.approx([0.04, 0.06, 0.1])
    assert entry["collision_volume"] == pytest.approx(0.06 * 0.04 * 0.1, rel=1e-3)
    assert len(entry["resting_poses"]) == 6  # a box rests on each of its faces


@pytest.mark.parametrize(("up", "height"), [("z", 0.03), ("y", 0.06), ("x", 0.1)])
def test_the_graspable_configuration_is_the_first_resting_pose(
    up: str, height: float, tmp_path: Path
) -> None:
    """The axis `graspable_up` stands vertical in the first resting pose (z: as modelled)."""
    slab = trimesh.creation.box((0.1, 0.06, 0.03))
    prepared = PreparedObject("slab", "slab", "mesh", slab, mass=0.2, graspable_up=up)
    entry = convert_object(prepared, ConvertOptions(), tmp_path, source_hash="slab")
    assert entry["resting_poses"][0]["height"] == pytest.approx(height / 2, abs=0.002)
    assert len(entry["resting_poses"]) == 6  # the others are kept


def test_density_sets_unknown_mass(tmp_path: Path) -> None:
    """Without a known mass the mass is density x volume."""
    mesh = write_box(tmp_path / "block.ply", (0.05, 0.05, 0.05))
    library = tmp_path / "lib"
    assert convert("mesh", mesh, "--name", "cube", "--density", "800", "--out", library) == 0
    assert read_manifest(library)["cube"]["mass"] == pytest.approx(800 * 0.05**3, rel=1e-3)


def test_reconversion_is_skipped_until_source_or_options_change(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Same source and options: nothing rewritten; a new source or option: converted again."""
    mesh = write_box(tmp_path / "block.stl", (0.06, 0.04, 0.1))
    library = tmp_path / "lib"
    args = ("mesh", mesh, "--name", "block", "--out", library)
    assert convert(*args) == 0
    xml = library / "block" / "object.xml"
    stamp = xml.stat().st_mtime_ns
    first = capsys.readouterr().out
    assert "block: 1 collision part (" in first  # a box is its own convex part
    assert f"library: {library} (1 converted, 0 unchanged)" in first
    assert convert(*args) == 0
    again = capsys.readouterr().out
    assert "block: unchanged, skipped" in again and "(0 converted, 1 unchanged)" in again
    assert xml.stat().st_mtime_ns == stamp
    assert convert(*args, "--threshold", "0.2") == 0
    assert "unchanged, skipped" not in capsys.readouterr().out
    assert xml.stat().st_mtime_ns != stamp
    write_box(mesh, (0.06, 0.04, 0.12))
    assert convert(*args, "--threshold", "0.2") == 0
    assert read_manifest(library)["block"]["dimensions"][2] == pytest.approx(0.12)


def test_concurrent_conversions_keep_both_entries(tmp_path: Path) -> None:
    """Two processes converting into one library leave a valid manifest holding both objects."""
    library = tmp_path / "lib"
    procs = [
        subprocess.Popen(
            [
                sys.executable,
                "-m",
                "asset_convert",
                "mesh",
                str(write_box(tmp_path / f"{name}.stl", size)),
                "--name",
                name,
                "--out",
                str(library),
            ],
            stderr=subprocess.PIPE,
            text=True,
        )
        for name, size in (("first", (0.05, 0.04, 0.08)), ("second", (0.07, 0.03, 0.05)))
    ]
    for proc in procs:
        _, err = proc.communicate(timeout=300)
        assert proc.returncode == 0, err
    manifest = json.loads((library / "manifest.json").read_text())
    assert sorted(manifest["objects"]) == ["first", "second"]
    assert all((library / name / "object.xml").is_file() for name in ("first", "second"))
    assert not [p.name for p in library.iterdir() if p.name.endswith((".tmp", ".old"))]


def test_millimetre_mesh_is_scaled_with_a_warning(tmp_path: Path) -> None:
    """A mesh 50 x 30 x 80 units across is taken as millimetres and scaled to metres."""
    mesh = write_box(tmp_path / "mm.obj", (50.0, 30.0, 80.0))
    library = tmp_path / "lib"
    with pytest.warns(UserWarning, match="millimetres"):
        assert convert("mesh", mesh, "--name", "mm_box", "--out", library) == 0
    dims = read_manifest(library)["mm_box"]["dimensions"]
    assert sorted(dims) == pytest.approx([0.03, 0.05, 0.08])


def textured_box(folder: Path, extents: tuple[float, float, float]) -> Path:
    """An OBJ box with UVs, a .mtl and a JPEG texture, as a scan would come."""
    folder.mkdir(parents=True, exist_ok=True)
    box = trimesh.creation.box(extents)
    box = trimesh.Trimesh(
        box.vertices[box.faces].reshape(-1, 3), np.arange(36).reshape(-1, 3), process=False
    )
    uv = np.random.default_rng(0).uniform(0, 1, size=(len(box.vertices), 2))
    image = Image.new("RGB", (16, 16), (200, 30, 30))
    box.visual = trimesh.visual.TextureVisuals(uv=uv, image=image)
    path = folder / "model.obj"
    box.export(path)
    return path


def test_mso_model_reuses_its_collision_parts(tmp_path: Path) -> None:
    """An MSO model keeps its own convex parts (two here) unless recomputation is asked for."""
    model = tmp_path / "mso" / "models" / "crate"
    textured_box(model, (0.08, 0.05, 0.06))
    for k, x in enumerate((-0.02, 0.02)):
        part = trimesh.creation.box((0.04, 0.05, 0.06))
        part.apply_translation([x, 0, 0])
        part.export(model / f"model_collision_{k}.obj")
    library = tmp_path / "lib"
    assert convert("mso", tmp_path / "mso", "--out", library) == 0
    entry = read_manifest(library)["crate"]
    assert entry["parts"] == 2 and entry["source"] == "mso" and entry["textured"]
    assert (library / "crate" / "texture.png").is_file()
    assert convert("mso", tmp_path / "mso", "--out", library, "--recompute-collision") == 0
    assert read_manifest(library)["crate"]["parts"] == 1  # CoACD: a box is one convex part


@pytest.mark.parametrize("suffix", [".obj", ".stl", ".ply", ".glb"])
def test_each_mesh_format_converts(suffix: str, tmp_path: Path) -> None:
    """obj, stl, ply and glb files all load with their size."""
    mesh = write_box(tmp_path / f"block{suffix}", (0.05, 0.03, 0.07))
    assert convert("mesh", mesh, "--name", "block", "--out", tmp_path / "lib") == 0
    dims = read_manifest(tmp_path / "lib")["block"]["dimensions"]
    assert sorted(dims) == pytest.approx([0.03, 0.05, 0.07])


def test_ycb_variant_folder_and_known_mass(tmp_path: Path) -> None:
    """A `tsdf` variant converts; a known id takes its table mass, an unknown one the density."""
    for object_id in ("004_sugar_box", "077_rubiks_cube"):
        textured_box(tmp_path / "ycb" / object_id / "tsdf", (0.06, 0.05, 0.04))
        (tmp_path / "ycb" / object_id / "tsdf" / "model.obj").rename(
            tmp_path / "ycb" / object_id / "tsdf" / "textured.obj"
        )
    library = tmp_path / "lib"
    assert convert("ycb", tmp_path / "ycb", "--out", library, "--density", "1000") == 0
    entries = read_manifest(library)
    assert entries["sugar_box"]["id"] == "004_sugar_box" and entries["sugar_box"]["mass"] == 0.514
    assert entries["rubiks_cube"]["mass"] == pytest.approx(1000 * 0.06 * 0.05 * 0.04, rel=1e-3)
