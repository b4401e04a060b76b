"""The real iCubGazeboV2_5 URDF from icub-models: legs and left arm dropped, 20k-face budget."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
import yourdfpy
from asset_convert.urdf import convert_urdf

icub_models = pytest.importorskip("icub_models")

DROP = ["l_hip_pitch", "r_hip_pitch", "l_shoulder_pitch"]
ARM = ["torso_pitch", "torso_roll", "torso_yaw", "r_shoulder_pitch", "r_shoulder_roll",
       "r_shoulder_yaw", "r_elbow", "r_wrist_prosup", "r_wrist_pitch", "r_wrist_yaw"]  # fmt: skip


@pytest.fixture(scope="module")
def icub(tmp_path_factory):
    """The converted upper body and its source URDF path."""
    urdf = icub_models.get_model_file("iCubGazeboV2_5")
    result = convert_urdf(
        urdf, tmp_path_factory.mktemp("icub") / "icub", drop=DROP, max_faces=20_000
    )
    return urdf, result


def test_upper_body_compiles_with_arm_torso_and_neck(icub):
    _, result = icub
    model = mujoco.MjModel.from_xml_path(str(result.mjcf_path))
    assert sorted(result.joints) == sorted([*ARM, "neck_pitch", "neck_roll", "neck_yaw"])
    assert "r_hand_dh_frame" in result.sites and "l_hand_dh_frame" not in result.sites
    assert model.body(1).name == "root_link" and model.nq == 13
    assert result.num_faces_out <= 20_000 < result.num_faces_in
    assert "icub-models" in (result.out_dir / "README.md").read_text()
    assert "CC BY-SA 4.0" in (result.out_dir / "LICENSE").read_text()


def test_hand_frame_follows_the_urdf(icub):
    urdf, result = icub
    model = mujoco.MjModel.from_xml_path(str(result.mjcf_path))
    data = mujoco.MjData(model)
    reference = yourdfpy.URDF.load(urdf, build_scene_graph=True, load_meshes=False)
    site = model.site("r_hand_dh_frame").id
    rng = np.random.default_rng(0)
    for _ in range(5):
        cfg = {name: rng.uniform(*model.joint(name).range) for name in ARM}
        for name, value in cfg.items():
            data.qpos[model.jnt_qposadr[model.joint(name).id]] = value
        mujoco.mj_kinematics(model, data)
        reference.update_cfg(cfg)
        transform = reference.get_transform("r_hand_dh_frame", reference.base_link)
        assert np.linalg.norm(data.site_xpos[site] - transform[:3, 3]) < 1e-3
        relative = data.site_xmat[site].reshape(3, 3).T @ transform[:3, :3]
        angle = np.arccos(np.clip((np.trace(relative) - 1.0) / 2.0, -1.0, 1.0))
        assert np.degrees(angle) < 1.0
