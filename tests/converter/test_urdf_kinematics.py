"""Kinematics and mass distribution of converted tiny URDFs match yourdfpy, also with welds."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
import yourdfpy
from asset_convert.urdf import convert_urdf
from urdf_samples import write_arm


@pytest.fixture(scope="module")
def urdf_path(tmp_path_factory):
    """The sample arm URDF."""
    return write_arm(tmp_path_factory.mktemp("arm"))


@pytest.fixture(scope="module")
def reference(urdf_path):
    """The sample arm as yourdfpy sees it (the reference kinematics)."""
    return yourdfpy.URDF.load(str(urdf_path), build_scene_graph=True, load_meshes=False)


def _convert(urdf_path, tmp_path, **options):
    """Convert and compile; returns the model and a data with the given options applied."""
    result = convert_urdf(urdf_path, tmp_path / "out", **options)
    model = mujoco.MjModel.from_xml_path(str(result.mjcf_path))
    return result, model, mujoco.MjData(model)


def _random_pose(model, data, reference, rng):
    """Set the same random joint values in MuJoCo and yourdfpy (mimic follower as its equality)."""
    cfg = {}
    for j in range(model.njnt):
        name = model.joint(j).name
        lo, hi = model.jnt_range[j] if model.jnt_limited[j] else (-np.pi, np.pi)
        cfg[name] = rng.uniform(lo, hi)
    if "slide_mirror" in cfg:
        cfg["slide_mirror"] = -cfg["slide"]
    for name, value in cfg.items():
        data.qpos[model.jnt_qposadr[model.joint(name).id]] = value
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    reference.update_cfg({n: v for n, v in cfg.items() if n in reference.actuated_joint_names})
    return cfg


def _assert_frame(reference, data, site_or_body, position, rotation, tol=1e-6):
    """A MuJoCo frame equals yourdfpy's transform of the same-named link."""
    transform = reference.get_transform(site_or_body, reference.base_link)
    np.testing.assert_allclose(position, transform[:3, 3], atol=tol)
    np.testing.assert_allclose(rotation.reshape(3, 3), transform[:3, :3], atol=tol)


def _urdf_mass_moments(reference):
    """Total mass, centre of mass and inertia about the world origin of all URDF links."""
    mass, first, second = 0.0, np.zeros(3), np.zeros((3, 3))
    for link in reference.robot.links:
        if link.inertial is None:
            continue
        origin = np.eye(4) if link.inertial.origin is None else link.inertial.origin
        pose = reference.get_transform(link.name, reference.base_link) @ origin
        rot, com, m = pose[:3, :3], pose[:3, 3], link.inertial.mass
        mass, first = mass + m, first + m * com
        second += rot @ link.inertial.inertia @ rot.T + m * (
            com @ com * np.eye(3) - np.outer(com, com)
        )
    return mass, first / mass, second


def _mujoco_mass_moments(model, data):
    """Total mass, centre of mass and inertia about the world origin of all MuJoCo bodies."""
    mass, first, second = 0.0, np.zeros(3), np.zeros((3, 3))
    for b in range(1, model.nbody):
        rot, com, m = data.ximat[b].reshape(3, 3), data.xipos[b], model.body_mass[b]
        mass, first = mass + m, first + m * com
        inertia = rot @ np.diag(model.body_inertia[b]) @ rot.T
        second += inertia + m * (com @ com * np.eye(3) - np.outer(com, com))
    return mass, first / mass, second


def test_sites_and_bodies_follow_urdf_kinematics(urdf_path, reference, tmp_path):
    _, model, data = _convert(urdf_path, tmp_path)
    rng = np.random.default_rng(0)
    for _ in range(10):
        _random_pose(model, data, reference, rng)
        for site in ("tool_frame", "finger_tip"):
            s = model.site(site).id
            _assert_frame(reference, data, site, data.site_xpos[s], data.site_xmat[s])
        for body in ("hand", "finger_mirror"):
            b = model.body(body).id
            _assert_frame(reference, data, body, data.xpos[b], data.xmat[b])


def test_merged_inertials_keep_mass_com_and_inertia(urdf_path, reference, tmp_path):
    _, model, data = _convert(urdf_path, tmp_path, weld=["elbow", "slide"])
    assert model.nbody - 1 == 4  # base, upper (+fore, tool_frame), hand (+finger), finger_mirror
    reference.update_cfg(np.zeros(len(reference.actuated_joint_names)))
    mujoco.mj_kinematics(model, data)
    mass, com, inertia = _urdf_mass_moments(reference)
    got_mass, got_com, got_inertia = _mujoco_mass_moments(model, data)
    assert got_mass == pytest.approx(mass)
    np.testing.assert_allclose(got_com, com, atol=1e-6)
    np.testing.assert_allclose(got_inertia, inertia, atol=1e-6)


def test_weld_makes_the_joint_rigid_and_keeps_its_child(urdf_path, reference, tmp_path):
    result, model, data = _convert(urdf_path, tmp_path, weld=["elbow"])
    assert "elbow" not in result.joints and result.welded == ["elbow"]
    assert model.body(model.site("tool_frame").bodyid[0]).name == "upper"
    assert model.geom("fore_visual").bodyid[0] == model.body("upper").id
    rng = np.random.default_rng(1)
    for _ in range(5):
        _random_pose(model, data, reference, rng)  # elbow stays at 0 in the reference
        s = model.site("tool_frame").id
        _assert_frame(reference, data, "tool_frame", data.site_xpos[s], data.site_xmat[s])


def test_drop_removes_the_child_subtree(urdf_path, tmp_path):
    result, model, _ = _convert(urdf_path, tmp_path, drop=["wrist"])
    assert result.joints == ["shoulder", "elbow"] and result.dropped == ["wrist"]
    assert result.bodies == ["base", "upper", "fore"]
    assert result.sites == ["tool_frame"] and model.neq == 0


def test_welding_a_mimicked_joint_drops_the_coupling_with_a_warning(urdf_path, tmp_path):
    result, model, _ = _convert(urdf_path, tmp_path, weld=["slide"])
    assert model.neq == 0
    assert any("'slide_mirror': mimics 'slide'" in w for w in result.warnings)
