"""`package://` resolution: explicit folders, folders above the URDF, icub-models' share."""

from __future__ import annotations

from pathlib import Path

import pytest
from asset_convert.errors import AssetConvertError
from asset_convert.urdf import convert_urdf
from asset_convert.urdf.packages import PackageResolver, icub_models_share
from urdf_samples import MESH_URI, write_arm, write_mesh


def test_package_found_in_a_folder_above_the_urdf(tmp_path):
    urdf = write_arm(tmp_path)
    resolver = PackageResolver(urdf)
    assert resolver.resolve(MESH_URI) == tmp_path / "sample_pkg" / "meshes" / "shell.stl"
    assert resolver.used == {"sample_pkg": tmp_path / "sample_pkg"}


def test_explicit_package_dir_wins(tmp_path):
    urdf = write_arm(tmp_path / "robots", with_mesh=False)
    other = tmp_path / "elsewhere" / "meshes_of_pkg"
    write_mesh(other / "meshes" / "shell.stl")
    with pytest.raises(AssetConvertError, match="mesh not found: package://sample_pkg/meshes"):
        convert_urdf(urdf, tmp_path / "out")
    result = convert_urdf(urdf, tmp_path / "out", package_dirs={"sample_pkg": other})
    assert result.num_faces_in == 2 * 1280


def test_relative_and_file_uris_resolve_next_to_the_urdf(tmp_path):
    mesh = write_mesh(tmp_path / "robot" / "meshes" / "shell.stl")
    resolver = PackageResolver(tmp_path / "robot" / "arm.urdf")
    assert resolver.resolve("meshes/shell.stl") == mesh
    assert resolver.resolve(f"file://{mesh}") == mesh


def test_icub_models_share_resolves_the_icub_package():
    share = icub_models_share()
    if share is None:
        pytest.skip("icub-models is not installed")
    resolver = PackageResolver(Path("/nonexistent/robot.urdf"))
    uri = "package://iCub/meshes/simmechanics/sim_sea_2-5_r_hand_prt-binary.stl"
    assert resolver.resolve(uri) == share / "iCub" / "meshes" / "simmechanics" / uri.split("/")[-1]
