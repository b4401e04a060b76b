"""The iCub model of the task: converted body, articulated right hand, cache, scene.

Contract (ARCHITECTURE.md "Robot model"): `robot_mjcf_path()`, `robot_spec()`, `scene_spec()`,
names of docs/task.md section 1, the robot as the task reads it in
`icub_grasp_env.robot.description.ICUB`, the tables behind it in `icub_grasp_env.robot.spec_tables`.
"""

from icub_grasp_env.robot.cache import robot_mjcf_path
from icub_grasp_env.robot.hand import hand_spec
from icub_grasp_env.robot.posture import set_initial_posture
from icub_grasp_env.robot.scene import add_object, robot_spec, scene_spec

__all__ = [
    "add_object",
    "hand_spec",
    "robot_mjcf_path",
    "robot_spec",
    "scene_spec",
    "set_initial_posture",
]
