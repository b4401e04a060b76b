"""Bad input gives one-line errors naming the problem and leaves no output folder behind."""

from __future__ import annotations

import pytest
from asset_convert.errors import AssetConvertError
from asset_convert.urdf import convert_urdf
from urdf_samples import write_arm


def _assert_fails_cleanly(tmp_path, urdf, match, **options):
    """Conversion raises a one-line error matching `match` and writes nothing in `tmp_path`."""
    before = sorted(p.name for p in tmp_path.iterdir())
    with pytest.raises(AssetConvertError, match=match) as info:
        convert_urdf(urdf, tmp_path / "out", **options)
    assert "\n" not in str(info.value)
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # no out/, no temporary sibling


def test_missing_file(tmp_path):
    _assert_fails_cleanly(tmp_path, tmp_path / "nope.urdf", r"URDF file not found: .*nope\.urdf")


def test_unparsable_urdf(tmp_path):
    broken = tmp_path / "broken.urdf"
    broken.write_text('<robot name="r"><link name="a"/><joint name="j" type="fixed">')
    _assert_fails_cleanly(tmp_path, broken, r"cannot parse URDF .*broken\.urdf: .*valid URDF")
    not_urdf = tmp_path / "scene.urdf"
    not_urdf.write_text("<mujoco/>")
    _assert_fails_cleanly(tmp_path, not_urdf, r"root element <mujoco>")


def test_mesh_not_found_names_the_uri(tmp_path):
    urdf = write_arm(tmp_path, mesh_uri="package://sample_pkg/meshes/missing.stl")
    _assert_fails_cleanly(
        tmp_path, urdf, r"mesh not found: package://sample_pkg/meshes/missing\.stl .*--package"
    )


def test_unknown_weld_joint_lists_close_matches(tmp_path):
    urdf = write_arm(tmp_path)
    _assert_fails_cleanly(
        tmp_path, urdf, r"unknown joint 'elbw' to weld: did you mean elbow", weld=["elbw"]
    )
    _assert_fails_cleanly(tmp_path, urdf, r"unknown joint 'qqq' to drop: no similar", drop=["qqq"])


def test_error_after_staging_removes_the_temporary_folder(tmp_path, monkeypatch):
    urdf = write_arm(tmp_path)

    def reject(_spec):
        raise ValueError("Error: simulated compiler failure\nElement name 'x'")

    monkeypatch.setattr("asset_convert.urdf.convert.precise_xml", reject)
    _assert_fails_cleanly(tmp_path, urdf, "MuJoCo rejected the converted model: Error: simulated")
