"""Fingertip touch bits read from MuJoCo contacts, on a tiny hand-made model."""

from __future__ import annotations

import mujoco
import numpy as np
from icub_grasp_env.envs.contacts import FingertipTouch

TIPS = ("thumb", "index", "middle", "ring", "little")


def _model(touching: set[str]) -> mujoco.MjModel:
    """Five tip boxes in a row; object boxes under those in `touching`, wall boxes elsewhere."""
    tips = "".join(
        f'<geom name="{f}_tip" type="box" size="0.01 0.01 0.01" pos="{0.05 * i} 0 0.0195"/>'
        for i, f in enumerate(TIPS)
    )
    parts = "".join(
        f'<geom type="box" size="0.01 0.01 0.01" pos="{0.05 * i} 0 0"/>'
        for i, f in enumerate(TIPS)
        if f in touching
    )
    walls = "".join(
        f'<geom type="box" size="0.01 0.01 0.01" pos="{0.05 * i} 0 0"/>'
        for i, f in enumerate(TIPS)
        if f not in touching
    )
    xml = f"""<mujoco><worldbody>
      <body name="hand"><freejoint/>{tips}</body>
      <body name="object"><freejoint/>
        <geom type="box" size="0.01 0.01 0.01" pos="1 0 0"/>{parts}
      </body>
      <body name="wall">{walls}</body>
    </worldbody></mujoco>"""
    return mujoco.MjModel.from_xml_string(xml)


def _touch(touching: set[str]) -> np.ndarray:
    model = _model(touching)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    tips = [model.geom(f"{f}_tip").id for f in TIPS]
    touch = FingertipTouch(model, tips, model.body("object").id)
    flags = touch.flags(data)
    vector = touch(data)
    assert flags == vector.tolist() and vector.dtype == np.float64
    return vector


def test_only_fingertips_on_the_object_count():
    np.testing.assert_array_equal(_touch({"thumb", "middle"}), [1, 0, 1, 0, 0])
    np.testing.assert_array_equal(_touch(set(TIPS)), [1, 1, 1, 1, 1])


def test_no_object_contact_gives_zeros():
    np.testing.assert_array_equal(_touch(set()), np.zeros(5))
