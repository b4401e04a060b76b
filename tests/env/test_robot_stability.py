"""The robot at the table holds its posture and stays stable under long and random control."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from icub_grasp_env.robot import add_object, scene_spec, set_initial_posture
from icub_grasp_env.robot.scene import object_area_centre
from icub_grasp_env.robot.spec_tables import (
    HAND_MOTORS,
    INITIAL_HAND_HEIGHT,
    OBJECT_AREA,
    TABLE_TOP_Z,
)

BOX_XML = """
<mujoco model="box">
  <worldbody>
    <body name="object">
      <geom name="object_collision_0" type="box" size="0.03 0.03 0.05" mass="0.3"
            condim="6" friction="0.5"/>
    </body>
  </worldbody>
</mujoco>
"""


@pytest.fixture(scope="module")
def model(tmp_path_factory) -> mujoco.MjModel:
    path = tmp_path_factory.mktemp("box") / "object.xml"
    path.write_text(BOX_XML)
    spec = scene_spec()
    x, y, z = object_area_centre()
    add_object(spec, path, (x, y, z + 0.05))
    return spec.compile()


def _assert_healthy(data: mujoco.MjData) -> None:
    warnings = {mujoco.mjtWarning(i).name: w.number for i, w in enumerate(data.warning) if w.number}
    assert warnings == {}
    assert np.isfinite(data.qpos).all() and np.isfinite(data.qvel).all()


def _run(model, data, seconds: float) -> None:
    for _ in range(round(seconds / model.opt.timestep)):
        mujoco.mj_step(model, data)


def test_initial_posture_puts_the_hand_above_the_table_beside_the_objects(model):
    data = mujoco.MjData(model)
    set_initial_posture(model, data)
    hand = data.site("r_hand_dh_frame").xpos
    assert hand[2] - TABLE_TOP_Z == pytest.approx(INITIAL_HAND_HEIGHT, abs=0.01)
    (x0, x1), y1 = OBJECT_AREA["x"], OBJECT_AREA["y"][1]
    assert x0 - 0.05 < hand[0] < x1 + 0.05 and y1 < hand[1] < y1 + 0.1  # beside the area
    palm_normal = data.site("r_hand_dh_frame").xmat.reshape(3, 3)[:, 2]
    assert palm_normal[2] < -0.5  # palm facing the table


def test_holding_the_initial_posture_for_4s_keeps_the_hand_still(model):
    data = mujoco.MjData(model)
    set_initial_posture(model, data)
    start = data.site("r_hand_dh_frame").xpos.copy()
    _run(model, data, 4.0)
    assert np.linalg.norm(data.site("r_hand_dh_frame").xpos - start) < 1e-3
    _assert_healthy(data)


def test_60s_holding_and_60s_closing_opening_raise_no_warning(model):
    data = mujoco.MjData(model)
    set_initial_posture(model, data)
    _run(model, data, 60.0)
    _assert_healthy(data)
    hand_ids = [model.actuator(m.name).id for m in HAND_MOTORS]
    open_ctrl = data.ctrl[hand_ids].copy()
    closed_ctrl = model.actuator_ctrlrange[hand_ids, 1]
    for cycle in range(30):  # 1 s closing, 1 s opening
        data.ctrl[hand_ids] = closed_ctrl if cycle % 2 == 0 else open_ctrl
        _run(model, data, 1.0)
        data.ctrl[hand_ids] = open_ctrl
        _run(model, data, 1.0)
    _assert_healthy(data)
    assert data.body("object").xpos[2] > TABLE_TOP_Z  # the object still stands on the table


def test_random_controls_across_the_ranges_stay_stable(model):
    data = mujoco.MjData(model)
    set_initial_posture(model, data)
    rng = np.random.default_rng(3)
    low, high = model.actuator_ctrlrange.T
    for _ in range(40):  # a new random target every 0.25 s, for 10 s
        data.ctrl[:] = rng.uniform(low, high)
        _run(model, data, 0.25)
    _assert_healthy(data)
