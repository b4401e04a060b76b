"""The articulated hand: couplings move the right joints, closing wraps around a cylinder."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from icub_grasp_env.robot import hand_spec
from icub_grasp_env.robot.hand import PALM_BOX_HALF, PALM_BOX_POS
from icub_grasp_env.robot.spec_tables import FINGERTIPS, HAND_JOINTS, HAND_MOTORS

PALM_Z = 0.2  # hand_spec puts the dh frame (palm facing +z) 0.2 m above the origin
GRASP_POINT = np.array([0.01, 0.0, PALM_Z + 0.03])  # where an object sits in the palm


@pytest.fixture(scope="module")
def model() -> mujoco.MjModel:
    return hand_spec().compile()


def _settle(model, data, ctrl: np.ndarray, seconds: float) -> None:
    data.ctrl[:] = ctrl
    for _ in range(int(seconds / model.opt.timestep)):
        mujoco.mj_step(model, data)


def _tip_distances(data) -> dict[str, float]:
    return {
        f: float(np.linalg.norm(data.site(f"{f}_touch").xpos - GRASP_POINT)) for f in FINGERTIPS
    }


def _joints(model, data) -> dict[str, float]:
    return {j.name: float(data.qpos[model.joint(j.name).qposadr[0]]) for j in HAND_JOINTS}


@pytest.mark.parametrize("motor", HAND_MOTORS, ids=lambda m: m.name)
def test_motor_moves_its_joints_only_and_closes_towards_palm(model, motor):
    data = mujoco.MjData(model)
    low = model.actuator_ctrlrange[:, 0].copy()
    _settle(model, data, low, 0.5)
    before_q, before_tips = _joints(model, data), _tip_distances(data)
    ctrl = low.copy()
    ctrl[model.actuator(motor.name).id] = motor.upper
    _settle(model, data, ctrl, 2.0)  # force-bounded: the pinky's six joints take ~1.5 s
    after_q, after_tips = _joints(model, data), _tip_distances(data)
    own = dict(motor.coupling)
    for name in after_q:
        moved = after_q[name] - before_q[name]
        if name in own:
            assert np.sign(moved) == np.sign(own[name]) and abs(moved) > 0.25, name
        else:
            assert abs(moved) < 1e-3, f"{motor.name} moved {name} by {moved:.4f}"
    length = data.actuator_length[model.actuator(motor.name).id]
    assert length == pytest.approx(motor.upper, abs=0.02)  # unloaded: reaches its target
    if motor.name != "r_hand_finger":  # the spread motor moves fingers sideways
        for finger in {j.split("_")[0] for j in own}:
            assert after_tips[finger] < before_tips[finger] - 0.01, finger


def test_distal_tendon_splits_equally_when_free(model):
    data = mujoco.MjData(model)
    ctrl = model.actuator_ctrlrange[:, 0].copy()
    ctrl[model.actuator("r_index_distal").id] = 1.2
    _settle(model, data, ctrl, 1.0)
    q = _joints(model, data)
    assert q["index_2"] == pytest.approx(0.6, abs=0.02)
    assert q["index_3"] == pytest.approx(0.6, abs=0.02)


def test_closing_on_a_cylinder_in_the_palm_touches_with_fingertips():
    spec = hand_spec()
    radius = 0.025
    palm_top = PALM_Z + PALM_BOX_POS[2] + PALM_BOX_HALF[2]
    spec.worldbody.add_geom(
        name="cylinder",
        type=mujoco.mjtGeom.mjGEOM_CYLINDER,
        size=[radius, 0.05, 0.0],
        pos=[0.03, 0.0, palm_top + radius + 0.001],
        quat=[np.sqrt(0.5), -np.sqrt(0.5), 0.0, 0.0],  # axis across the palm (y)
    )
    model = spec.compile()
    data = mujoco.MjData(model)
    _settle(model, data, np.zeros(model.nu), 0.5)
    assert not data.sensordata.any()
    ctrl = model.actuator_ctrlrange[:, 1].copy()
    ctrl[model.actuator("r_hand_finger").id] = 0.0
    _settle(model, data, ctrl, 2.0)
    touching = [f for f in FINGERTIPS if data.sensor(f"{f}_touch").data[0] > 0.0]
    assert len(touching) >= 3, touching
    assert np.isfinite(data.qpos).all()
