"""Bad input to asset-convert ycb / mesh: a one-line error (exit 2) and no library entry."""

from __future__ import annotations

import random
from collections.abc import Callable
from pathlib import Path

import pytest
import trimesh
from asset_convert.cli import main as asset_convert


def missing_folder(tmp: Path) -> list[str]:
    return ["ycb", str(tmp / "no_such_folder")]


def folder_without_objects(tmp: Path) -> list[str]:
    (tmp / "empty" / "003_cracker_box" / "google_16k").mkdir(parents=True)
    return ["ycb", str(tmp / "empty")]


def not_a_mesh(tmp: Path) -> list[str]:
    (tmp / "notes.txt").write_text("not a mesh\n")
    return ["mesh", str(tmp / "notes.txt"), "--name", "notes"]


def garbage_obj(tmp: Path) -> list[str]:
    (tmp / "garbage.obj").write_bytes(b"\x00\x01 this is no wavefront file \xff\n")
    return ["mesh", str(tmp / "garbage.obj"), "--name", "garbage"]


def random_bytes_obj(tmp: Path) -> list[str]:
    (tmp / "noise.obj").write_bytes(random.Random(0).randbytes(4096))
    return ["mesh", str(tmp / "noise.obj"), "--name", "noise"]


def one_triangle(tmp: Path) -> list[str]:
    (tmp / "triangle.obj").write_text("v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nf 1 2 3\n")
    return ["mesh", str(tmp / "triangle.obj"), "--name", "triangle"]


def nan_vertex(tmp: Path) -> list[str]:
    """A tetrahedron whose fourth vertex is NaN."""
    vertices = "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv nan 0 0.1\n"
    (tmp / "nan.obj").write_text(vertices + "f 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n")
    return ["mesh", str(tmp / "nan.obj"), "--name", "nan"]


def huge_mesh(tmp: Path) -> list[str]:
    """80,000 units across: 80 m as millimetres, no graspable object in any unit."""
    trimesh.creation.box((80_000.0, 30_000.0, 50_000.0)).export(tmp / "huge.stl")
    return ["mesh", str(tmp / "huge.stl"), "--name", "huge"]


def ambiguous_mesh(tmp: Path) -> list[str]:
    """30 units across: a 30 cm object in centimetres or a 3 cm one in millimetres."""
    trimesh.creation.box((30.0, 20.0, 10.0)).export(tmp / "thirty.stl")
    return ["mesh", str(tmp / "thirty.stl"), "--name", "thirty"]


def empty_mesh(tmp: Path) -> list[str]:
    (tmp / "empty.obj").write_text("# no vertices, no faces\n")
    return ["mesh", str(tmp / "empty.obj"), "--name", "empty"]


def flat_box() -> trimesh.Trimesh:
    """A closed box squashed to zero thickness: 12 triangles, no volume."""
    box = trimesh.creation.box((0.1, 0.1, 0.02))
    box.vertices[:, 2] = 0.0
    return box


def flat_mesh(tmp: Path) -> list[str]:
    flat_box().export(tmp / "flat.stl")
    return ["mesh", str(tmp / "flat.stl"), "--name", "flat"]


def flat_ycb_scan(tmp: Path) -> list[str]:
    folder = tmp / "ycb" / "099_sheet" / "google_16k"
    folder.mkdir(parents=True)
    flat_box().export(folder / "textured.obj")
    return ["ycb", str(tmp / "ycb")]


CASES: dict[str, tuple[Callable[[Path], list[str]], str]] = {
    "missing folder": (missing_folder, "no such folder"),
    "folder with no objects": (folder_without_objects, "no YCB objects found"),
    "not a mesh": (not_a_mesh, "not a mesh file"),
    "garbage obj": (garbage_obj, "cannot be read as a mesh: nothing in its"),
    "random-bytes obj": (random_bytes_obj, "cannot be read as a mesh: nothing in its"),
    "one-triangle mesh": (one_triangle, "degenerate (1 triangle; a closed solid needs at least 4)"),
    "nan vertex": (nan_vertex, "1 of 4 vertices have non-finite coordinates"),
    "80,000 units across": (huge_mesh, "80000 units across is no graspable object"),
    "30 units across": (ambiguous_mesh, "ambiguous; give its unit: --scale 0.01"),
    "empty mesh": (empty_mesh, "empty"),
    "zero-volume mesh": (flat_mesh, "zero volume"),
    "zero-volume scan": (flat_ycb_scan, "zero volume"),
}


@pytest.mark.parametrize("case", list(CASES))
def test_bad_input_gives_one_line_error_and_no_entry(
    case: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Each bad input: exit 2, one stderr line naming the problem, nothing in the library."""
    make, expected = CASES[case]
    library = tmp_path / "lib"
    assert asset_convert([*make(tmp_path), "--out", str(library)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert expected in err
    assert not library.exists() or not [p for p in library.iterdir() if p.name != ".manifest.lock"]


@pytest.mark.parametrize(
    ("flag", "value"),
    [
        ("--jobs", "0"),
        ("--threshold", "1.5"),
        ("--density", "-1"),
        ("--scale", "0"),
        ("--scale", "nan"),
    ],
)
def test_bad_option_gives_one_line_error(
    flag: str, value: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """An out-of-range option is named in a one-line error."""
    trimesh.creation.box((0.05, 0.05, 0.05)).export(tmp_path / "cube.stl")
    args = ["mesh", str(tmp_path / "cube.stl"), "--name", "cube", "--out", str(tmp_path / "lib")]
    assert asset_convert([*args, flag, value]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and flag in err
