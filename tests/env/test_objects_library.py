"""The object library API: sets, names, resolution order, close matches, lazy built-ins."""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import pytest
import trimesh
from asset_convert.cli import main as asset_convert
from icub_grasp_env.errors import UnknownObjectError
from icub_grasp_env.objects import list_objects, object_sets, resolve
from icub_grasp_env.objects.builtin import builtin_library
from icub_grasp_env.objects.procedural import procedural_shape

PAPER = [
    "sugar_box",
    "tomato_soup_can",
    "mustard_bottle",
    "pudding_box",
    "potted_meat_can",
    "bleach_cleanser",
    "power_drill",
]


@pytest.fixture(autouse=True)
def _tmp_dirs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A fresh cache and an empty user library per test."""
    monkeypatch.setenv("ICUB_GRASP_CACHE", str(tmp_path / "cache"))
    monkeypatch.setenv("ICUB_GRASP_ASSETS", str(tmp_path / "library"))
    return tmp_path


def test_object_sets_hold_the_paper_objects_and_the_procedural_set() -> None:
    """ycb_video is the seven paper objects by short name; procedural has >= 100 names."""
    sets = object_sets()
    assert sets["ycb_video"] == PAPER
    assert len(sets["procedural"]) >= 100 and sets["procedural"][0] == "proc_000"
    assert set(sets["ycb_video"]) | set(sets["procedural"]) <= set(list_objects())


def test_listing_generates_nothing() -> None:
    """Built-ins are made on demand: listing them writes no object."""
    list_objects()
    object_sets()
    assert not [p for p in builtin_library().iterdir() if not p.name.startswith(".")]


def test_procedural_set_is_seeded_and_varied() -> None:
    """The same name always gives the same shape; the set spans kinds, sizes and masses."""
    shapes = [procedural_shape(name) for name in object_sets()["procedural"]]
    assert procedural_shape("proc_042") == shapes[42]
    assert len({s.kind for s in shapes}) >= 8
    longest = np.array([max(s.size) for s in shapes])
    assert 0.04 <= longest.min() < 0.07 and 0.17 < longest.max() <= 0.20
    masses = np.array([s.mass for s in shapes])
    assert 0.1 <= masses.min() < 0.2 and 0.9 < masses.max() <= 1.0


def test_full_id_and_short_name_resolve_to_the_same_proxy() -> None:
    """`021_bleach_cleanser` and `bleach_cleanser` give one proxy; a second call reuses it."""
    by_id = resolve("021_bleach_cleanser")
    by_name = resolve("bleach_cleanser")
    assert by_id.mjcf_path == by_name.mjcf_path and by_id.source == "proxy"
    assert by_id.mass == pytest.approx(1.131)
    stamp = by_id.mjcf_path.stat().st_mtime_ns
    assert resolve("bleach_cleanser").mjcf_path.stat().st_mtime_ns == stamp


def test_unknown_name_lists_close_matches() -> None:
    """A misspelt name raises UnknownObjectError naming the objects it may have meant."""
    with pytest.raises(UnknownObjectError, match="bleach_cleanser"):
        resolve("bleach_cleaner")
    with pytest.raises(UnknownObjectError, match="sugar_box"):
        resolve("sugarbox")


def test_converted_model_is_preferred_and_the_choice_logged_once(
    _tmp_dirs: Path, caplog: pytest.LogCaptureFixture
) -> None:
    """With a converted `bleach_cleanser` in the library, resolve uses it and says so once."""
    caplog.set_level(logging.INFO, logger="icub_grasp_env.objects")
    assert "bleach_cleanser" not in [r.getMessage().split(":")[0] for r in caplog.records]
    mesh = _tmp_dirs / "bottle.stl"
    trimesh.creation.cylinder(radius=0.04, height=0.25).export(mesh)
    library = _tmp_dirs / "library"
    assert asset_convert(["mesh", str(mesh), "--name", "bleach_cleanser", "--mass", "1.1"]) == 0
    asset = resolve("021_bleach_cleanser")
    resolve("bleach_cleanser")
    assert asset.source == "mesh" and asset.mjcf_path.is_relative_to(library)
    assert "bleach_cleanser" in list_objects() and object_sets()["library"] == ["bleach_cleanser"]
    said = [r for r in caplog.records if r.getMessage().startswith("bleach_cleanser:")]
    assert len(said) == 1 and "converted model" in said[0].getMessage()


def test_mjcf_path_resolves_as_a_file_object() -> None:
    """A path to an object MJCF resolves with source "file", mass and size from the compile."""
    proxy = resolve("pudding_box")
    asset = resolve(str(proxy.mjcf_path))
    assert asset.source == "file" and asset.mjcf_path == proxy.mjcf_path.resolve()
    assert asset.mass == pytest.approx(0.187)
    assert asset.size == pytest.approx(proxy.size, abs=0.002)
    with pytest.raises(UnknownObjectError, match="no such object MJCF"):
        resolve("/nonexistent/object.xml")


def test_first_resting_pose_is_the_object_standing_as_modelled() -> None:
    """The bleach bottle first stands upright (height along z), origin at its centre of mass."""
    asset = resolve("bleach_cleanser")
    x, y = asset.resting_poses[0][1:3]
    tilt = np.rad2deg(2 * np.arcsin(min(1.0, np.hypot(x, y))))
    assert tilt < 5.0
    assert 0.25 * asset.size[2] < asset.resting_heights[0] < 0.5 * asset.size[2]
    assert len(asset.resting_poses) >= 2  # it can also lie on its side


def test_the_listing_cli_says_what_each_name_resolves_to(
    _tmp_dirs: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from icub_grasp_env.objects.__main__ import main as list_cli

    mesh = _tmp_dirs / "mug.stl"
    trimesh.creation.cylinder(radius=0.04, height=0.1).export(mesh)
    assert asset_convert(["mesh", str(mesh), "--name", "mug", "--mass", "0.3"]) == 0
    capsys.readouterr()
    assert list_cli([]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith(f"library: {_tmp_dirs / 'library'}")
    assert "set 'library': 1 objects" in lines and "set 'ycb_video': 7 objects" in lines
    rows = {line.split()[0]: line.split()[1:3] for line in lines if line.startswith("  ")}
    assert rows["mug"] == ["mesh", "0.300"] and rows["sugar_box"][0] == "proxy"
    assert "proc_000" not in rows
    assert lines[-1].endswith("... and 128 procedural shapes proc_000..proc_127")
