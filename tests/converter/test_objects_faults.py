"""asset-convert under faults: units judged from the size, a batch past a bad object, a killed run.

(Bad single meshes and their reasons are in test_objects_errors.py.)
"""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import trimesh
from asset_convert.atomic import temp_folder
from asset_convert.cli import main as asset_convert
from asset_convert.objects.manifest import read_manifest


def convert(*args: object) -> int:
    """Run the CLI in this process."""
    return asset_convert([str(a) for a in args])


def test_centimetre_mesh_is_scaled_with_a_warning(tmp_path: Path) -> None:
    """5 units across fits centimetres only (5 m, 5 mm are no graspable object)."""
    trimesh.creation.box((5.0, 3.0, 2.0)).export(tmp_path / "cm.stl")
    library = tmp_path / "lib"
    with pytest.warns(UserWarning, match="taken as centimetres and scaled by 0.01"):
        assert convert("mesh", tmp_path / "cm.stl", "--name", "cm_box", "--out", library) == 0
    dims = read_manifest(library)["cm_box"]["dimensions"]
    assert sorted(dims) == pytest.approx([0.02, 0.03, 0.05])


@pytest.mark.parametrize(
    ("extents", "scale"),
    [((80_000.0, 30_000.0, 50_000.0), "1e-6"), ((30.0, 20.0, 10.0), "0.001")],
)
def test_scale_converts_what_the_size_leaves_open(
    extents: tuple[float, float, float], scale: str, tmp_path: Path
) -> None:
    """Refused sizes (no unit fits, or two) convert with the unit given by --scale."""
    trimesh.creation.box(extents).export(tmp_path / "box.stl")
    library = tmp_path / "lib"
    assert convert("mesh", tmp_path / "box.stl", "--name", "box", "--out", library) == 2
    assert (
        convert("mesh", tmp_path / "box.stl", "--name", "box", "--scale", scale, "--out", library)
        == 0
    )
    dims = read_manifest(library)["box"]["dimensions"]
    assert sorted(dims) == pytest.approx(sorted(np.array(extents) * float(scale)))


def ycb_object(root: Path, object_id: str, extents: tuple[float, float, float]) -> None:
    """A YCB download folder `<id>/google_16k/textured.obj` holding a box."""
    folder = root / object_id / "google_16k"
    folder.mkdir(parents=True)
    trimesh.creation.box(extents).export(folder / "textured.obj")


def test_ycb_batch_goes_on_past_a_bad_object_and_exits_non_zero(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The bad second object fails; the third is still converted; the failure is listed."""
    ycb = tmp_path / "ycb"
    ycb_object(ycb, "003_cracker_box", (0.06, 0.16, 0.21))
    ycb_object(ycb, "004_sugar_box", (0.09, 0.05, 0.17))
    (ycb / "004_sugar_box" / "google_16k" / "textured.obj").write_bytes(
        random.Random(0).randbytes(4096)
    )
    ycb_object(ycb, "005_tomato_soup_can", (0.07, 0.07, 0.1))
    library = tmp_path / "lib"
    assert convert("ycb", ycb, "--out", library) == 2
    out, err = capsys.readouterr()
    assert sorted(read_manifest(library)) == ["cracker_box", "tomato_soup_can"]
    assert not (library / "sugar_box").exists()
    assert "sugar_box: FAILED: " in out and "(2 converted, 0 unchanged, 1 failed)" in out
    assert len(err.strip().splitlines()) == 1, err
    assert "1 of 3 objects failed" in err and "sugar_box: " in err and "cannot be read" in err
    # the fixed object converts on the next run; the others are unchanged
    ycb_object(tmp_path / "fixed", "004_sugar_box", (0.09, 0.05, 0.17))
    fixed = tmp_path / "fixed" / "004_sugar_box" / "google_16k" / "textured.obj"
    fixed.replace(ycb / "004_sugar_box" / "google_16k" / "textured.obj")
    assert convert("ycb", ycb, "--out", library) == 0
    assert "(1 converted, 2 unchanged)" in capsys.readouterr().out


def leftovers(library: Path, name: str) -> list[Path]:
    """The temporary build folders of `name` in `library`."""
    return [p for p in library.glob(f".{name}.*.tmp") if p.is_dir()]


def test_folder_of_a_killed_conversion_is_removed_by_the_next_run(tmp_path: Path) -> None:
    """kill -9 mid-conversion leaves `.ring.<hex>.<host>-<pid>.tmp/`; the next run removes it,
    and keeps the folder of a writer that still runs (this process)."""
    library = tmp_path / "lib"
    trimesh.creation.torus(major_radius=0.05, minor_radius=0.015).export(tmp_path / "ring.stl")
    args = ["mesh", str(tmp_path / "ring.stl"), "--name", "ring", "--out", str(library)]
    proc = subprocess.Popen([sys.executable, "-m", "asset_convert", *args])
    deadline = time.monotonic() + 120
    while not leftovers(library, "ring") and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.01)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert proc.returncode == -signal.SIGKILL, "the conversion ended before it could be killed"
    (stale,) = leftovers(library, "ring")
    assert stale.name.endswith(f"-{proc.pid}.tmp")
    live = temp_folder(library, "live")

    trimesh.creation.box((0.05, 0.04, 0.03)).export(tmp_path / "cube.stl")
    assert convert("mesh", tmp_path / "cube.stl", "--name", "cube", "--out", library) == 0
    assert leftovers(library, "ring") == [] and live.is_dir()
    assert sorted(read_manifest(library)) == ["cube"]
