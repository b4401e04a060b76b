"""ICubGrasp-v0: multi-fingered grasping with the iCub humanoid in MuJoCo (the RESPRECT task)."""

from icub_grasp_env.errors import IcubGraspError

__all__ = ["IcubGraspError", "register_envs"]


def register_envs() -> None:
    """Register the env ids with Gymnasium (called on import and by the entry point)."""
    try:
        from icub_grasp_env.registration import register_all
    except ImportError:  # the env layer is not built yet
        return
    register_all()


register_envs()
