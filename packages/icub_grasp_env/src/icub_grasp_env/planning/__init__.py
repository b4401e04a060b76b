"""Grasp planning: object point cloud, superquadric fit, grasp pose on it, and the arm's IK."""

from icub_grasp_env.planning.grasp import (
    DEFAULT_CONES,
    FRONT_TOP_CONE,
    SIDE_CONE,
    ApproachCone,
    GraspPose,
    GraspScoreWeights,
    axis_vector,
    plan_grasp,
    plan_grasps,
    pregrasp_pose,
)
from icub_grasp_env.planning.ik import IKResult, IKSolver, chain_model, solve_ik
from icub_grasp_env.planning.pointcloud import depth_to_points, segmentation_mask
from icub_grasp_env.planning.superquadric import Superquadric
from icub_grasp_env.planning.superquadric_fit import fit_superquadric

__all__ = [
    "DEFAULT_CONES",
    "FRONT_TOP_CONE",
    "SIDE_CONE",
    "ApproachCone",
    "GraspPose",
    "GraspScoreWeights",
    "IKResult",
    "IKSolver",
    "Superquadric",
    "axis_vector",
    "chain_model",
    "depth_to_points",
    "fit_superquadric",
    "plan_grasp",
    "plan_grasps",
    "pregrasp_pose",
    "segmentation_mask",
    "solve_ik",
]
