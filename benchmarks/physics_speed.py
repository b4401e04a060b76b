"""Raw mj_step rate of the robot at the table (with an object in reach) and of the hand alone.

Usage: `python benchmarks/physics_speed.py [--seconds S]`. One thread; prints steps/s with nq/nv/nu.
Target (issue 2): >= 10k raw steps/s for the robot at the table on one core.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import mujoco
from icub_grasp_env.robot import add_object, hand_spec, scene_spec, set_initial_posture
from icub_grasp_env.robot.scene import object_area_centre

BOX_XML = """
<mujoco model="box">
  <worldbody>
    <body name="object">
      <geom name="object_collision_0" type="box" size="0.035 0.025 0.08" mass="0.5"
            condim="6" friction="0.5"/>
    </body>
  </worldbody>
</mujoco>
"""


def steps_per_second(model: mujoco.MjModel, data: mujoco.MjData, seconds: float) -> float:
    """mj_step calls per wall-clock second over about `seconds` of stepping (after a warm-up)."""
    for _ in range(200):
        mujoco.mj_step(model, data)
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        for _ in range(500):
            mujoco.mj_step(model, data)
        steps += 500
    return steps / (time.perf_counter() - start)


def robot_at_table() -> tuple[mujoco.MjModel, mujoco.MjData]:
    """The scene with a box standing in the middle of the object area, robot in its posture."""
    spec = scene_spec()
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "object.xml"
        path.write_text(BOX_XML)
        x, y, z = object_area_centre()
        add_object(spec, path, (x, y, z + 0.08))
        model = spec.compile()
    data = mujoco.MjData(model)
    set_initial_posture(model, data)
    return model, data


def hand_alone() -> tuple[mujoco.MjModel, mujoco.MjData]:
    """The hand on a fixed palm, fingers closing."""
    model = hand_spec().compile()
    data = mujoco.MjData(model)
    data.ctrl[:] = model.actuator_ctrlrange[:, 1]
    return model, data


def main() -> None:
    """Print one line per model."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=3.0, help="stepping time per model")
    args = parser.parse_args()
    for name, build in (("robot at table + box", robot_at_table), ("hand alone", hand_alone)):
        model, data = build()
        rate = steps_per_second(model, data, args.seconds)
        print(
            f"{name:22s} nq={model.nq:3d} nv={model.nv:3d} nu={model.nu:3d} "
            f"contacts={data.ncon:2d}  {rate:8.0f} mj_step/s"
        )


if __name__ == "__main__":
    main()
