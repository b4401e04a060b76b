"""A foreign or broken library manifest: each bad entry is one line naming the entry and the field,
the other objects stay usable, and the built-in objects never depend on it."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import trimesh
from asset_convert.cli import main as asset_convert
from icub_grasp_env.errors import ObjectLibraryError
from icub_grasp_env.objects import list_objects, object_sets, resolve
from icub_grasp_env.objects.__main__ import main as list_cli

OBJECT_XML = """<mujoco model="{name}">
  <worldbody>
    <body name="object"><geom type="box" size="0.03 0.03 0.05" mass="0.3"/></body>
  </worldbody>
</mujoco>
"""


@pytest.fixture(scope="module")
def cache(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One cache for the module, so the built-in proxies are made once."""
    return tmp_path_factory.mktemp("cache")


@pytest.fixture(autouse=True)
def library(tmp_path: Path, cache: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """An empty user library per test (the env reads $ICUB_GRASP_ASSETS)."""
    monkeypatch.setenv("ICUB_GRASP_CACHE", str(cache))
    monkeypatch.setenv("ICUB_GRASP_ASSETS", str(tmp_path / "library"))
    (tmp_path / "library").mkdir()
    return tmp_path / "library"


def entry(library: Path, name: str, **fields: object) -> dict:
    """A valid entry for `name` with its object.xml on disk, then `fields` set (None: removed)."""
    (library / name).mkdir(exist_ok=True)
    (library / name / "object.xml").write_text(OBJECT_XML.format(name=name))
    made = {
        "name": name,
        "id": name,
        "source": "mesh",
        "mass": 0.3,
        "dimensions": [0.06, 0.06, 0.1],
        "mjcf": f"{name}/object.xml",
        "resting_poses": [{"quat": [1.0, 0.0, 0.0, 0.0], "height": 0.05}],
    }
    made.update(fields)
    return {k: v for k, v in made.items() if v is not None}


def write_manifest(library: Path, entries: dict[str, dict], fmt: object = 1) -> Path:
    path = library / "manifest.json"
    path.write_text(json.dumps({"format": fmt, "objects": entries}))
    return path


BAD = {  # entry name -> (its bad field, the message's key facts)
    "heavy": ({"mass": "heavy"}, "field 'mass': 'heavy' is not a positive finite number (kg)"),
    "nomodel": ({"mjcf": None}, "field 'mjcf' is missing"),
    "flat": ({"resting_poses": "x"}, "field 'resting_poses': 'x' is not a non-empty list"),
    "negative": ({"mass": -1}, "field 'mass': -1 is not a positive finite number"),
    "escape": (
        {"mjcf": "../../../etc/passwd"},
        "field 'mjcf': '../../../etc/passwd' leads outside the library folder",
    ),
    "tilted": (
        {"resting_poses": [{"quat": [1, 0, 0, 0], "height": 0.05}, {"quat": [2, 0], "height": 1}]},
        "field 'resting_poses[1].quat': [2, 0] is not 4 finite numbers of norm 1",
    ),
}


def test_each_bad_entry_is_one_line_and_the_good_one_resolves(library: Path) -> None:
    """Listing skips the bad entries; resolving one raises its line; `mug` still resolves."""
    entries = {"mug": entry(library, "mug")}
    entries |= {name: entry(library, name, **bad) for name, (bad, _) in BAD.items()}
    manifest = write_manifest(library, entries)
    assert object_sets()["library"] == ["mug"]
    assert "mug" in list_objects() and not set(BAD) & set(list_objects())
    assert resolve("mug").mass == pytest.approx(0.3)
    for name, (_, expected) in BAD.items():
        with pytest.raises(ObjectLibraryError) as caught:
            resolve(name)
        message = str(caught.value)
        assert "\n" not in message and expected in message, message
        assert message.startswith(f"{manifest}: object {name!r}: ")


def test_a_bad_scan_of_a_paper_object_is_an_error_not_its_proxy(library: Path) -> None:
    """The user meant a converted `sugar_box`: its bad entry is named, the proxy is not used."""
    write_manifest(library, {"sugar_box": entry(library, "sugar_box", mass=float("nan"))})
    with pytest.raises(ObjectLibraryError, match="'sugar_box': field 'mass': nan is not"):
        resolve("004_sugar_box")


def test_a_model_outside_the_library_is_refused_even_when_it_exists(
    tmp_path: Path, library: Path
) -> None:
    """An absolute path to a real object MJCF elsewhere is no path inside the library."""
    (tmp_path / "elsewhere").mkdir()
    outside = tmp_path / "elsewhere" / "object.xml"
    outside.write_text(OBJECT_XML.format(name="stray"))
    write_manifest(library, {"stray": entry(library, "stray", mjcf=str(outside))})
    with pytest.raises(ObjectLibraryError, match="leads outside the library folder"):
        resolve("stray")


def test_unknown_format_hides_the_library_only_and_is_not_overwritten(
    tmp_path: Path, library: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """`format: 99`: the user's objects are unusable (named in one line), the built-in proxy
    resolves, and asset-convert refuses to rewrite the manifest."""
    manifest = write_manifest(library, {"mug": entry(library, "mug")}, fmt=99)
    before = manifest.read_text()
    assert object_sets()["library"] == [] and "mug" not in list_objects()
    with pytest.raises(ObjectLibraryError, match="manifest format 99 is not the one"):
        resolve("mug")
    assert resolve("sugar_box").source == "proxy"
    trimesh.creation.box((0.05, 0.04, 0.03)).export(tmp_path / "cube.stl")
    assert asset_convert(["mesh", str(tmp_path / "cube.stl"), "--name", "cube"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "manifest format 99" in err
    assert manifest.read_text() == before


def test_corrupt_manifest_leaves_the_builtin_objects_and_the_listing_working(
    library: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A half-written manifest: proxies and procedural shapes resolve, the listing CLI prints
    them and the problem in one line (exit 1), no traceback."""
    (library / "manifest.json").write_text('{"format": 1, "objects": {"mug": {"na')
    assert resolve("bleach_cleanser").source == "proxy"
    assert resolve("proc_003").source == "procedural"
    assert set(object_sets()["ycb_video"]) <= set(list_objects())
    with pytest.raises(ObjectLibraryError, match="not a valid object manifest"):
        resolve("mug")
    assert list_cli([]) == 1
    out, err = capsys.readouterr()
    assert "  sugar_box " in out and "  power_drill " in out and "Traceback" not in out + err
    (line,) = err.strip().splitlines()
    assert line.startswith("unusable: ") and "not a valid object manifest" in line


def test_listing_cli_lists_the_good_entries_and_one_line_per_bad_one(
    library: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    entries = {"mug": entry(library, "mug")}
    entries |= {name: entry(library, name, **bad) for name, (bad, _) in BAD.items()}
    write_manifest(library, entries)
    assert list_cli([]) == 1
    out, err = capsys.readouterr()
    rows = {line.split()[0] for line in out.splitlines() if line.startswith("  ")}
    assert "mug" in rows and not set(BAD) & rows
    lines = err.strip().splitlines()
    assert len(lines) == len(BAD) and "Traceback" not in err
    for line, name in zip(lines, sorted(BAD), strict=True):
        assert f"object {name!r}: {BAD[name][1]}" in line


def test_train_cli_with_a_bad_entry_is_one_line_and_exits_non_zero(
    tmp_path: Path, library: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """`train --obj heavy`: one stderr line naming the entry and the field, no run folder."""
    from resprect_agent.train import main as train

    write_manifest(library, {"heavy": entry(library, "heavy", mass="heavy")})
    out = tmp_path / "run"
    args = ["--method", "sac", "--obj", "heavy", "--preset", "cpu", "--device", "cpu"]
    assert train([*args, "--total-timesteps", "10", "--out", str(out), "--no-progress"]) != 0
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert "object 'heavy': field 'mass': 'heavy'" in line
    assert not out.exists()
