"""The ICubGrasp-v0 task: the env class and its parts (action, reward, termination, reset).

`ICubGraspEnv` and the planner interface load on first access, so the pure parts (reward,
termination, action) import without building any model.
"""

from __future__ import annotations

from importlib import import_module

_EXPORTS = {
    "ICubGraspEnv": "icub_grasp_env.envs.grasp_env",
    "GraspPlanner": "icub_grasp_env.envs.grasp_planners",
    "SuperquadricPlanner": "icub_grasp_env.envs.grasp_planners",
}
__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    """Import an exported name from its module on first use."""
    if name not in _EXPORTS:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(import_module(_EXPORTS[name]), name)
