"""ICubGrasp-v0: multi-fingered grasping with the iCub humanoid in MuJoCo (the RESPRECT task)."""

import os

# The grasp planner renders depth from the head camera even in state mode: with no display and no
# choice made by the user, pick headless EGL before mujoco is first imported.
if "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY"):
    os.environ["MUJOCO_GL"] = "egl"

from icub_grasp_env.errors import IcubGraspError

__all__ = ["IcubGraspError", "register_envs"]


def register_envs() -> None:
    """Register the env ids with Gymnasium (called on import and by the entry point)."""
    from icub_grasp_env.registration import register_all

    register_all()


register_envs()
