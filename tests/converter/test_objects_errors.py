"""Bad input to asset-convert ycb / mesh: a one-line error (exit 2) and no library entry."""

from __future__ import annotations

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


def empty_mesh(tmp: Path) -> list[str]:
    (tmp / "empty.obj").write_text("# no vertices, no faces\n")
    return ["mesh", str(tmp / "empty.obj"), "--name", "empty"]


def flat_mesh(tmp: Path) -> list[str]:
    square = trimesh.Trimesh(
        [[0, 0, 0], [0.1, 0, 0], [0.1, 0.1, 0], [0, 0.1, 0]], [[0, 1, 2], [0, 2, 3]]
    )
    square.export(tmp / "flat.stl")
    return ["mesh", str(tmp / "flat.stl"), "--name", "flat"]


def flat_ycb_scan(tmp: Path) -> list[str]:
    folder = tmp / "ycb" / "099_sheet" / "google_16k"
    folder.mkdir(parents=True)
    square = trimesh.Trimesh(
        [[0, 0, 0], [0.1, 0, 0], [0.1, 0.1, 0], [0, 0.1, 0]], [[0, 1, 2], [0, 2, 3]]
    )
    square.export(folder / "textured.obj")
    return ["ycb", str(tmp / "ycb")]


CASES: dict[str, tuple[Callable[[Path], list[str]], str]] = {
    "missing folder": (missing_folder, "no such folder"),
    "folder with no objects": (folder_without_objects, "no YCB objects found"),
    "not a mesh": (not_a_mesh, "not a mesh file"),
    "garbage obj": (garbage_obj, "empty"),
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
    ("flag", "value"), [("--jobs", "0"), ("--threshold", "1.5"), ("--density", "-1")]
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
