"""The head camera: object point clouds for the planner and RGB frames for pixel observations."""

from __future__ import annotations

import os

import mujoco
import numpy as np

from icub_grasp_env.errors import ModelBuildError
from icub_grasp_env.planning import depth_to_points, segmentation_mask

PLANNING_SIZE = (480, 640)  # (height, width) of the depth and segmentation images, as the authors'


def _renderer(model: mujoco.MjModel, size: tuple[int, int]) -> mujoco.Renderer:
    """An offscreen renderer, or a one-line error saying how to get an OpenGL backend."""
    try:
        return mujoco.Renderer(model, *size)
    except mujoco.FatalError as exc:
        backend = os.environ.get("MUJOCO_GL", "default (GLFW, needs a display)")
        raise ModelBuildError(
            f"no OpenGL context for the head camera with MUJOCO_GL={backend} ({exc}); set "
            "MUJOCO_GL=egl (Debian: libegl1 libgl1-mesa-dri) or osmesa (libosmesa6) before "
            "importing mujoco"
        ) from exc


class HeadCamera:
    """Offscreen renderers of one camera of one model (shadows off: they dominate the cost)."""

    def __init__(self, model: mujoco.MjModel, camera_id: int, image_size: tuple[int, int] | None):
        self.camera_id = camera_id
        self.fovy = float(model.cam_fovy[camera_id])
        self._planning = _renderer(model, PLANNING_SIZE)
        self._frames = None if image_size is None else _renderer(model, image_size)
        for renderer in (self._planning, self._frames):
            if renderer is not None:
                renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = False

    def object_points(self, data: mujoco.MjData, geom_ids: np.ndarray) -> np.ndarray:
        """World points (N, 3) of the pixels showing one of `geom_ids` (depth + segmentation)."""
        renderer = self._planning
        renderer.update_scene(data, camera=self.camera_id)
        renderer.enable_segmentation_rendering()
        mask = segmentation_mask(renderer.render(), geom_ids)
        renderer.disable_segmentation_rendering()
        renderer.enable_depth_rendering()
        depth = renderer.render()
        renderer.disable_depth_rendering()
        return depth_to_points(
            depth, mask, self.fovy, data.cam_xpos[self.camera_id], data.cam_xmat[self.camera_id]
        )

    def frame(self, data: mujoco.MjData) -> np.ndarray:
        """The RGB image (H, W, 3) uint8 at the observation size."""
        self._frames.update_scene(data, camera=self.camera_id)
        return self._frames.render()

    def close(self) -> None:
        """Free the GL contexts."""
        for renderer in (self._planning, self._frames):
            if renderer is not None:
                renderer.close()
