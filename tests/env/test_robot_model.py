"""The generated iCub model: names, ranges, contact bits, options and its cached folder."""

from __future__ import annotations

import os
import subprocess
import sys

import icub_models
import mujoco
import numpy as np
import pytest
import yourdfpy
from icub_grasp_env.robot import robot_mjcf_path, scene_spec
from icub_grasp_env.robot.hand import LOCKED_RANGE
from icub_grasp_env.robot.icub import COLLISION_BODIES
from icub_grasp_env.robot.physics import THUMB_BIT
from icub_grasp_env.robot.spec_tables import (
    ARM_JOINTS,
    FINGERTIPS,
    HAND_JOINTS,
    HAND_MOTORS,
    NECK_JOINTS,
)


@pytest.fixture(scope="module")
def model() -> mujoco.MjModel:
    return scene_spec().compile()


@pytest.fixture(scope="module")
def urdf_joints() -> dict[str, yourdfpy.Joint]:
    robot = yourdfpy.URDF.load(
        icub_models.get_model_file("iCubGazeboV2_5"), build_scene_graph=False, load_meshes=False
    ).robot
    return {j.name: j for j in robot.joints}


def test_articulated_joints_are_exactly_body_and_hand(model):
    names = {model.joint(i).name for i in range(model.njnt)}
    expected = set(ARM_JOINTS) | set(NECK_JOINTS) | {j.name for j in HAND_JOINTS}
    assert names == expected
    assert all(model.jnt_type[i] == mujoco.mjtJoint.mjJNT_HINGE for i in range(model.njnt))


def test_hand_joint_ranges_match_tables(model):
    for joint in HAND_JOINTS:
        upper = joint.upper + LOCKED_RANGE if joint.locked else joint.upper
        np.testing.assert_allclose(model.joint(joint.name).range, [joint.lower, upper])


def test_body_joint_ranges_and_actuators_follow_urdf(model, urdf_joints):
    for name in ARM_JOINTS + NECK_JOINTS:
        limit = urdf_joints[name].limit
        np.testing.assert_allclose(
            model.joint(name).range, [limit.lower, limit.upper], atol=1e-5
        )  # MJCF keeps 6 digits
        act = model.actuator(name)
        np.testing.assert_allclose(
            act.ctrlrange, [limit.lower, limit.upper], atol=1e-5
        )  # MJCF keeps 6 digits
        assert 100.0 <= -act.biasprm[1] <= 990.0  # position servo kp


def test_hand_actuators_match_tables(model):
    for motor in HAND_MOTORS:
        act = model.actuator(motor.name)
        np.testing.assert_allclose(act.ctrlrange, [motor.lower, motor.upper])
        assert act.trntype == mujoco.mjtTrn.mjTRN_TENDON
        tendon = model.tendon(motor.name).id
        adr, num = model.tendon_adr[tendon], model.tendon_num[tendon]
        wraps = {
            model.joint(model.wrap_objid[k]).name: model.wrap_prm[k] for k in range(adr, adr + num)
        }
        assert wraps == dict(motor.coupling)


def test_fingertips_sensors_frame_and_camera(model):
    for finger in FINGERTIPS:
        geom = model.geom(f"{finger}_tip_collision")
        assert geom.friction[0] == 3.5 and geom.condim == 4
        assert model.sensor(f"{finger}_touch").type == mujoco.mjtSensor.mjSENS_TOUCH
        assert model.geom(f"{finger}_2_collision").friction[0] == 1.0
    assert model.site("r_hand_dh_frame").bodyid == model.body("r_hand").id
    assert model.camera("head_camera").fovy == pytest.approx(42.46)
    assert model.body(model.camera("head_camera").bodyid[0]).name == "head"
    table = model.geom("table")
    np.testing.assert_allclose(table.size, [0.5, 1.0, 0.05])
    np.testing.assert_allclose(table.pos, [-0.68, 0.0, 0.9])


def test_physics_options(model):
    assert model.opt.timestep == 0.005
    assert model.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC and model.opt.impratio > 1
    assert model.opt.iterations == 20 and model.opt.noslip_iterations > 0
    assert model.vis.quality.shadowsize == 0


def test_hand_arm_table_and_floor_collide_with_the_right_partners(model):
    hand_bodies = {model.body(j.name).id for j in HAND_JOINTS} | {model.body("r_hand").id}
    arm_bodies = {model.body(name).id for name in COLLISION_BODIES}
    thumb_bodies = {model.body(j.name).id for j in HAND_JOINTS if j.finger == "thumb"}
    for i in range(model.ngeom):
        geom = model.geom(i)
        colliding = geom.contype[0] or geom.conaffinity[0]
        bits = (int(geom.contype[0]), int(geom.conaffinity[0]))
        if geom.bodyid[0] in thumb_bodies and colliding:
            assert bits == (1 | THUMB_BIT, 0), geom.name  # touches the fingers' phalanges
        elif geom.bodyid[0] == model.body("r_hand").id and colliding:
            assert bits == (1, 0), geom.name  # the palm: object and table only
        elif geom.bodyid[0] in hand_bodies and colliding:
            assert bits == (1, THUMB_BIT), geom.name
        elif geom.bodyid[0] in arm_bodies and colliding:
            assert bits == (1, 0), geom.name  # object and table, not the hand
        elif geom.bodyid[0] == 0:
            assert geom.name in {"table", "floor"} and bits == (2, 1)
        else:
            assert not colliding, f"{geom.name} of the head or legs collides"
    hand_collision = [
        i
        for i in range(model.ngeom)
        if model.geom_bodyid[i] in hand_bodies and model.geom_contype[i]
    ]
    assert len(hand_collision) == 1 + 5 * 3  # palm box + 3 phalanges per finger
    arm_collision = [
        i
        for i in range(model.ngeom)
        if model.geom_bodyid[i] in arm_bodies and model.geom_contype[i]
    ]
    assert len(arm_collision) == len(COLLISION_BODIES)  # one fitted capsule each


def test_visual_meshes_within_face_budget(model):
    from icub_grasp_env.robot.icub import FACE_BUDGET

    faces = int(model.mesh_facenum.sum())
    assert 0.5 * FACE_BUDGET < faces <= FACE_BUDGET


def test_model_folder_keeps_attribution():
    folder = robot_mjcf_path().parent
    readme = (folder / "README.md").read_text()
    assert (
        "icub-models" in readme
        and "CC BY-SA 4.0" in readme
        and "articulated right hand" in readme.lower()
    )
    assert "Attribution-ShareAlike 4.0" in (folder / "LICENSE").read_text()
    assert (folder / "body.xml").is_file() and any((folder / "assets").glob("*.stl"))


def test_concurrent_first_builds_both_succeed(tmp_path):
    code = "from icub_grasp_env.robot import robot_mjcf_path; print(robot_mjcf_path())"
    env = {**os.environ, "ICUB_GRASP_CACHE": str(tmp_path)}
    procs = [
        subprocess.Popen([sys.executable, "-c", code], env=env, stdout=subprocess.PIPE, text=True)
        for _ in range(2)
    ]
    outputs = [p.communicate(timeout=120)[0].strip() for p in procs]
    assert [p.returncode for p in procs] == [0, 0]
    assert outputs[0] == outputs[1]
    assert mujoco.MjModel.from_xml_path(outputs[0]).nu == len(HAND_MOTORS) + 13
    leftovers = [p.name for p in (tmp_path / "robot").iterdir() if p.name.endswith(".tmp")]
    assert leftovers == []


def test_failed_build_raises_one_line_error_and_leaves_nothing(tmp_path, monkeypatch):
    from asset_convert.errors import AssetConvertError
    from icub_grasp_env.errors import ModelBuildError
    from icub_grasp_env.robot import icub

    def broken(out_dir):
        out_dir.mkdir()
        raise AssetConvertError("cannot read mesh x.stl: truncated; check the file")

    monkeypatch.setenv("ICUB_GRASP_CACHE", str(tmp_path))
    monkeypatch.setattr(icub, "build_robot", broken)
    with pytest.raises(ModelBuildError, match=r"^building the iCub model failed: cannot read mesh"):
        robot_mjcf_path()
    assert [p for p in (tmp_path / "robot").iterdir() if p.suffix != ".lock"] == []


def test_cache_key_follows_build_options(monkeypatch):
    from icub_grasp_env.robot import cache, icub

    key = cache.cache_key()
    assert cache.cache_key() == key
    monkeypatch.setattr(icub, "FACE_BUDGET", icub.FACE_BUDGET + 1)
    assert cache.cache_key() != key


def test_add_object_rejects_a_missing_file(tmp_path):
    from icub_grasp_env.errors import ModelBuildError
    from icub_grasp_env.robot import add_object

    with pytest.raises(ModelBuildError, match="not found"):
        add_object(scene_spec(), tmp_path / "nope.xml", (0.0, 0.0, 1.0))
