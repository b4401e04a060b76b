"""The robot description: the spaces follow it, and the generated model holds what it names."""

from __future__ import annotations

from dataclasses import replace

import mujoco
import numpy as np
import pytest
from icub_grasp_env.envs.action import ActionMapping, action_space
from icub_grasp_env.envs.observation import observation_space
from icub_grasp_env.robot import robot_spec, scene_spec
from icub_grasp_env.robot.description import ICUB, RobotDescription, tip_geom
from icub_grasp_env.robot.spec_tables import HandMotor

EXTRA_MOTOR = HandMotor("r_extra", 0.0, 1.0, (("index_1", 1.0),), 20.0)


def spaces_of(robot: RobotDescription) -> tuple[int, int, int]:
    """Sizes of the action, the `joints` and the `touch` observations for `robot`."""
    obs = observation_space(robot, "state", False, (64, 64), hand_frame=True)
    return action_space(robot).shape[0], obs["joints"].shape[0], obs["touch"].shape[0]


def test_the_icub_spaces():
    assert spaces_of(ICUB) == (15, 9, 5)


def test_another_motor_grows_the_action_and_the_joints_observation():
    variant = replace(ICUB, motors=(*ICUB.motors, EXTRA_MOTOR))
    assert spaces_of(variant) == (16, 10, 5)
    mapping = ActionMapping(variant.motors, np.zeros(10), np.ones(10))
    assert mapping.dim == 16 and mapping.names[-1] == "r_extra"
    assert mapping.scales[-1] == EXTRA_MOTOR.action_step


def test_another_fingertip_grows_the_touch_observation():
    variant = replace(ICUB, fingertips=(*ICUB.fingertips, "sixth"))
    assert spaces_of(variant) == (15, 9, 6)


@pytest.fixture(scope="module")
def model() -> mujoco.MjModel:
    return scene_spec().compile()


def test_the_model_holds_every_name_of_the_description(model):
    for name in ICUB.motor_names:
        model.actuator(name)
    for finger in ICUB.fingertips:
        model.geom(tip_geom(finger))
    model.site(ICUB.end_effector)
    model.body(ICUB.hand_link)
    model.camera(ICUB.head_camera)
    joints = {*ICUB.arm_joints, *ICUB.gaze_joints, *ICUB.initial_posture, *ICUB.parked_arm}
    joints |= {name for start in ICUB.ik_starts for name in start}
    for name in joints:
        model.joint(name)
    assert set(ICUB.spread_motors) <= set(ICUB.motor_names)


def test_the_hand_takes_its_settings_from_default_classes(model):
    spec = robot_spec()  # the generated file, read back
    for name in ("finger", "finger_tip", "thumb", "thumb_tip", "hand_marker"):
        assert spec.find_default(name) is not None, name
    assert spec.geom(tip_geom("index")).classname.name == "finger_tip"
    assert spec.geom(tip_geom("thumb")).classname.name == "thumb_tip"
    assert spec.actuator(ICUB.motors[0].name).classname.name == "hand"
    tip = model.geom(tip_geom("index"))
    assert tip.friction[0] == 3.5 and tip.condim[0] == 4
