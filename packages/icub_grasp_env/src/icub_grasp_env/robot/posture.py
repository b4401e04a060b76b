"""Putting a compiled robot model into its initial posture (docs/task.md section 1)."""

from __future__ import annotations

import mujoco

from icub_grasp_env.robot.description import ICUB


def set_initial_posture(model: mujoco.MjModel, data: mujoco.MjData) -> None:
    """Joints at the initial posture, actuator targets holding it, velocities zero; runs
    mj_forward."""
    for name, value in ICUB.initial_posture.items():
        joint = model.joint(name)
        data.qpos[joint.qposadr[0]] = value
        data.qvel[joint.dofadr[0]] = 0.0
    for i in range(model.nu):
        name = model.actuator(i).name
        data.ctrl[i] = ICUB.initial_motors.get(name, ICUB.initial_posture.get(name, 0.0))
    mujoco.mj_forward(model, data)
