"""Depth views of the scene for planners that fuse several: the head camera's and virtual ones.

A virtual view is a free MuJoCo camera put anywhere around the object: in this simulation a
planner may look from where the robot's head cannot, which a real robot could only approach by
moving its head or recording frames as it moves. Each view keeps the pixels of the object and
the table (what a planner's volume should hold) and drops the robot's and the background's.
"""

from __future__ import annotations

import mujoco
import numpy as np

from icub_grasp_env.envs.camera import PLANNING_SIZE, HeadCamera
from icub_grasp_env.planning import segmentation_mask
from icub_grasp_env.planning.tsdf import DepthView

VIRTUAL_SIZE = (240, 320)  # (height, width): VGN's training images were 320 x 240


class SceneViews:
    """Renders depth views of one state of `data`, the object's and the table's pixels valid."""

    def __init__(
        self,
        camera: HeadCamera,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        object_geoms: np.ndarray,
        table_geom: int,
    ):
        self.camera, self.data = camera, data
        self.object_geoms = np.asarray(object_geoms)
        self.scene_geoms = np.append(self.object_geoms, table_geom)
        self.free_fovy = float(model.vis.global_.fovy)  # MuJoCo's free cameras use this
        self._head: DepthView | None = None

    def _view(
        self,
        camera: int | mujoco.MjvCamera,
        size: tuple[int, int],
        fovy: float,
        pose: tuple[np.ndarray, np.ndarray],
    ) -> DepthView:
        depth, segmentation = self.camera.depth_and_segmentation(self.data, camera, size)
        valid = segmentation_mask(segmentation, self.scene_geoms)
        target = segmentation_mask(segmentation, self.object_geoms)
        return DepthView(depth, valid, target, fovy, pose[0], pose[1])

    def head(self) -> DepthView:
        """The head camera's view at the planning resolution (640 x 480), rendered once."""
        if self._head is None:
            cam = self.camera.camera_id
            pose = (self.data.cam_xpos[cam].copy(), self.data.cam_xmat[cam].reshape(3, 3).copy())
            self._head = self._view(cam, PLANNING_SIZE, self.camera.fovy, pose)
        return self._head

    def virtual(
        self, target: np.ndarray, distance: float, azimuth_deg: float, elevation_deg: float
    ) -> DepthView:
        """A free camera `distance` m from `target`, looking at it (MuJoCo's angle convention).

        The camera looks along (cos el cos az, cos el sin az, sin el): azimuth about world z from
        +x, elevation negative when looking down.
        """
        camera = mujoco.MjvCamera()
        camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        camera.lookat[:], camera.distance = target, distance
        camera.azimuth, camera.elevation = azimuth_deg, elevation_deg
        az, el = np.deg2rad(azimuth_deg), np.deg2rad(elevation_deg)
        forward = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
        up = np.array([-np.sin(el) * np.cos(az), -np.sin(el) * np.sin(az), np.cos(el)])
        rotation = np.stack([np.cross(forward, up), up, -forward], axis=1)
        pose = (np.asarray(target, dtype=float) - distance * forward, rotation)
        return self._view(camera, VIRTUAL_SIZE, self.free_fovy, pose)
