"""The converted MJCF of a tiny URDF: compiles, carries joints, geoms, sites, meshes, provenance."""

from __future__ import annotations

import hashlib

import mujoco
import numpy as np
import pytest
import trimesh
from asset_convert.errors import AssetConvertError
from asset_convert.urdf import convert_urdf
from urdf_samples import write_arm


@pytest.fixture(scope="module")
def converted(tmp_path_factory):
    """The sample arm converted once with default options, plus its compiled model."""
    root = tmp_path_factory.mktemp("arm")
    urdf = write_arm(root)
    (urdf.parent / "LICENSE").write_text("Sample licence text\n")
    result = convert_urdf(urdf, root / "out")
    return urdf, result, mujoco.MjModel.from_xml_path(str(result.mjcf_path))


def test_joints_keep_type_axis_range_and_dynamics(converted):
    _, result, model = converted
    assert result.joints == ["shoulder", "elbow", "wrist", "slide", "slide_mirror"]
    shoulder, elbow, wrist, slide = (
        model.joint(n) for n in ("shoulder", "elbow", "wrist", "slide")
    )
    assert shoulder.type == mujoco.mjtJoint.mjJNT_HINGE
    np.testing.assert_allclose(shoulder.range, [-1.5, 1.2])
    np.testing.assert_allclose(model.jnt_axis[shoulder.id], [0, 0, 1])
    np.testing.assert_allclose(model.dof_damping[model.jnt_dofadr[shoulder.id]], 0.3)
    np.testing.assert_allclose(model.dof_frictionloss[model.jnt_dofadr[shoulder.id]], 0.1)
    np.testing.assert_allclose(
        model.jnt_axis[elbow.id], np.array([0, 1, 1]) / np.sqrt(2), atol=1e-6
    )
    assert model.jnt_limited[elbow.id] and not model.jnt_limited[wrist.id]
    assert slide.type == mujoco.mjtJoint.mjJNT_SLIDE
    np.testing.assert_allclose(slide.range, [0.0, 0.04])


def test_mimic_joint_becomes_a_joint_equality(converted):
    _, _, model = converted
    eq = model.equality("slide_mirror_mimic")
    assert eq.type == mujoco.mjtEq.mjEQ_JOINT
    assert model.joint(eq.obj1id[0]).name == "slide_mirror"
    assert model.joint(eq.obj2id[0]).name == "slide"
    np.testing.assert_allclose(eq.data[:2], [0.0, -1.0])


def test_root_is_fixed_and_named_after_the_root_link(converted):
    _, _, model = converted
    assert model.body(1).name == "base"
    assert model.body_jntnum[1] == 0 and model.body_parentid[1] == 0


def test_geoms_are_named_and_classed_visual_or_collision(converted):
    _, _, model = converted
    visual, collision = model.geom("upper_visual"), model.geom("upper_collision_0")
    assert (visual.contype[0], visual.conaffinity[0], visual.group[0]) == (0, 0, 2)
    assert collision.group[0] == 3 and collision.contype[0] == 1
    np.testing.assert_allclose(model.geom("base_visual").rgba, [0, 0, 1, 1])
    np.testing.assert_allclose(model.geom("base_collision_0").size, [0.1, 0.1, 0.05])
    np.testing.assert_allclose(model.geom("hand_collision_0").size[0], 0.03)
    np.testing.assert_allclose(model.geom("hand_collision_1").size[:2], [0.01, 0.02])


def test_meshes_are_scaled_and_shared_per_file_and_scale(converted):
    _, result, model = converted
    assert model.nmesh == 2  # shell.stl at two scales; visual and collision of `upper` share one
    assert model.geom("upper_visual").dataid == model.geom("upper_collision_0").dataid
    assert sorted(p.name for p in (result.out_dir / "assets").iterdir()) == [
        "shell.stl",
        "shell_2.stl",
    ]
    for geom, half_extent in (("upper_visual", 0.03), ("fore_visual", 0.06)):
        mesh = model.geom(geom).dataid[0]  # a 30 mm sphere scaled by 0.001 (x by 0.002 for fore)
        start, count = model.mesh_vertadr[mesh], model.mesh_vertnum[mesh]
        vertices = model.mesh_vert[start : start + count]
        extents = np.sort(
            np.abs(vertices).max(axis=0)
        )  # MuJoCo re-orients meshes to principal axes
        np.testing.assert_allclose(extents, [0.03, 0.03, half_extent], rtol=1e-4)


def test_fixed_frames_become_sites_in_the_parent_body(converted):
    _, result, model = converted
    assert set(result.sites) == {"tool_frame", "finger_tip"}
    assert model.body(model.site("tool_frame").bodyid[0]).name == "fore"
    np.testing.assert_allclose(model.site("tool_frame").pos, [0.2, 0.0, 0.03])


def test_output_folder_holds_model_assets_readme_and_licence(converted):
    urdf, result, _ = converted
    assert sorted(p.name for p in result.out_dir.iterdir()) == [
        "LICENSE",
        "README.md",
        "assets",
        "robot.xml",
    ]
    text = (result.out_dir / "README.md").read_text()
    assert hashlib.sha256(urdf.read_bytes()).hexdigest() in text
    assert f"mujoco {mujoco.__version__}" in text
    assert f"mesh faces in: {result.num_faces_in}" in text
    assert "Sample licence text" in (result.out_dir / "LICENSE").read_text()
    assert not [p for p in result.out_dir.parent.iterdir() if p.name.startswith(".")]


def test_existing_output_needs_overwrite(converted, tmp_path):
    urdf, _, _ = converted
    out = tmp_path / "out"
    (out / "stale").mkdir(parents=True)
    with pytest.raises(AssetConvertError, match="already exists; pass --overwrite"):
        convert_urdf(urdf, out)
    result = convert_urdf(urdf, out, overwrite=True)
    assert result.mjcf_path.is_file() and not (out / "stale").exists()
    assert [p.name for p in tmp_path.iterdir()] == ["out"]


def test_floating_root_gets_a_free_joint(converted, tmp_path):
    urdf, _, _ = converted
    result = convert_urdf(urdf, tmp_path / "out", fixed_root=False, sites_for_fixed_frames=False)
    model = mujoco.MjModel.from_xml_path(str(result.mjcf_path))
    assert model.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE and model.nq == 7 + 5
    assert model.nsite == 0 and result.sites == []


@pytest.mark.parametrize("extension", ["obj", "dae"])
def test_obj_and_dae_meshes_are_converted_to_stl(tmp_path, extension):
    urdf = write_arm(tmp_path, mesh_uri=f"package://sample_pkg/meshes/shell.{extension}")
    mesh = trimesh.creation.icosphere(subdivisions=3, radius=30.0)
    mesh.export(tmp_path / "sample_pkg" / "meshes" / f"shell.{extension}")
    result = convert_urdf(urdf, tmp_path / "out")
    model = mujoco.MjModel.from_xml_path(str(result.mjcf_path))
    assert model.nmesh == 2 and result.num_faces_in == 2 * len(mesh.faces)
    assert sorted(p.suffix for p in (result.out_dir / "assets").iterdir()) == [".stl", ".stl"]


def test_flat_mesh_is_kept_as_visual_without_collision(tmp_path):
    urdf = write_arm(tmp_path, mesh_uri="package://sample_pkg/meshes/plate.stl")
    plate = trimesh.Trimesh(
        [[0, 0, 0], [40, 0, 0], [0, 40, 0], [40, 40, 0]], [[0, 1, 2], [1, 3, 2]]
    )
    plate.export(tmp_path / "sample_pkg" / "meshes" / "plate.stl")
    result = convert_urdf(urdf, tmp_path / "out")
    model = mujoco.MjModel.from_xml_path(str(result.mjcf_path))
    assert model.geom("upper_visual").type == mujoco.mjtGeom.mjGEOM_MESH
    assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "upper_collision_0") == -1
    assert "geom 'upper_collision_0': mesh plate is flat; no collision" in result.warnings
