"""Forward kinematics of the converted arm agree with the source URDF (yourdfpy)."""

from __future__ import annotations

import icub_models
import mujoco
import numpy as np
import pytest
import yourdfpy
from icub_grasp_env.robot import robot_spec
from icub_grasp_env.robot.spec_tables import ARM_JOINTS, ROBOT_ROOT_Z


@pytest.fixture(scope="module")
def urdf() -> yourdfpy.URDF:
    return yourdfpy.URDF.load(
        icub_models.get_model_file("iCubGazeboV2_5"), build_scene_graph=True, load_meshes=False
    )


def _mujoco_pose(model, data, cfg: dict[str, float]) -> np.ndarray:
    """4x4 pose of r_hand_dh_frame relative to root_link after setting `cfg`."""
    for name, value in cfg.items():
        data.qpos[model.joint(name).qposadr[0]] = value
    mujoco.mj_kinematics(model, data)
    pose = np.eye(4)
    pose[:3, :3] = data.site("r_hand_dh_frame").xmat.reshape(3, 3)
    pose[:3, 3] = data.site("r_hand_dh_frame").xpos - np.array([0.0, 0.0, ROBOT_ROOT_Z])
    return pose


def test_hand_frame_matches_urdf_for_random_arm_configurations(urdf):
    model = robot_spec().compile()
    data = mujoco.MjData(model)
    rng = np.random.default_rng(7)
    for _ in range(20):
        cfg = {name: rng.uniform(*model.joint(name).range) for name in ARM_JOINTS}
        urdf.update_cfg(cfg)
        expected = urdf.get_transform("r_hand_dh_frame", "root_link")
        actual = _mujoco_pose(model, data, cfg)
        assert np.linalg.norm(actual[:3, 3] - expected[:3, 3]) < 1e-3
        cos = (np.trace(actual[:3, :3].T @ expected[:3, :3]) - 1.0) / 2.0
        assert np.degrees(np.arccos(np.clip(cos, -1.0, 1.0))) < 1.0


def test_root_is_fixed_at_one_metre():
    model = robot_spec().compile()
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    np.testing.assert_allclose(data.body("root_link").xpos, [0.0, 0.0, ROBOT_ROOT_Z])
    assert model.body("root_link").jntnum[0] == 0
