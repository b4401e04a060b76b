"""The head camera: object point clouds for the planner and RGB frames for pixel observations."""

from __future__ import annotations

import os

import mujoco
import numpy as np

from icub_grasp_env.errors import ModelBuildError
from icub_grasp_env.planning import depth_to_points, segmentation_mask

PLANNING_SIZE = (480, 640)  # (height, width) of the depth and segmentation images, as the authors'


_GL_PROCESS: int | None = None  # the process that made this module's first GL context


def offscreen_renderer(model: mujoco.MjModel, size: tuple[int, int]) -> mujoco.Renderer:
    """An offscreen renderer, or a one-line error saying how to get an OpenGL backend.

    EGL does not survive fork: a forked process whose parent already rendered would hang in
    its first render, so it gets an error naming the fix instead.
    """
    global _GL_PROCESS
    backend = os.environ.get("MUJOCO_GL", "default (GLFW, needs a display)")
    if _GL_PROCESS not in (None, os.getpid()) and backend == "egl":
        raise ModelBuildError(
            "this process was forked from one that had rendered with EGL, which hangs after a "
            "fork; reset no env in the parent before forking, or start the workers with spawn "
            "(gym.make_vec(..., vectorization_mode='async', vector_kwargs={'context': 'spawn'}))"
        )
    try:
        renderer = mujoco.Renderer(model, *size)
    except mujoco.FatalError as exc:
        raise ModelBuildError(
            f"no OpenGL context for the head camera with MUJOCO_GL={backend} ({exc}); set "
            "MUJOCO_GL=egl (Debian: libegl1 libgl1-mesa-dri) or osmesa (libosmesa6) before "
            "importing mujoco"
        ) from exc
    _GL_PROCESS = os.getpid()
    return renderer


class HeadCamera:
    """Offscreen renderers of one camera of one model (shadows off: they dominate the cost).

    The GL contexts are made on first use, in the process that renders: an env made in one
    process and used in a forked one (gymnasium's AsyncVectorEnv makes one in the parent to
    read its spaces) must not carry a GL context across the fork, where EGL hangs.
    """

    def __init__(self, model: mujoco.MjModel, camera_id: int, image_size: tuple[int, int] | None):
        self.camera_id = camera_id
        self.fovy = float(model.cam_fovy[camera_id])
        self._model, self._image_size = model, image_size
        self._renderers: dict[tuple[int, int], mujoco.Renderer] = {}

    def _renderer(self, size: tuple[int, int]) -> mujoco.Renderer:
        """The renderer of this image size, made on first use."""
        if size not in self._renderers:
            renderer = offscreen_renderer(self._model, size)
            renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = False
            self._renderers[size] = renderer
        return self._renderers[size]

    def object_points(self, data: mujoco.MjData, geom_ids: np.ndarray) -> np.ndarray:
        """World points (N, 3) of the pixels showing one of `geom_ids` (depth + segmentation)."""
        depth, segmentation = self.depth_and_segmentation(data, self.camera_id, PLANNING_SIZE)
        return depth_to_points(
            depth,
            segmentation_mask(segmentation, geom_ids),
            self.fovy,
            data.cam_xpos[self.camera_id],
            data.cam_xmat[self.camera_id],
        )

    def depth_and_segmentation(
        self, data: mujoco.MjData, camera: int | mujoco.MjvCamera, size: tuple[int, int]
    ) -> tuple[np.ndarray, np.ndarray]:
        """Depth (H, W) and segmentation (H, W, 2) of `camera` (this one's id, or a free one)."""
        renderer = self._renderer(size)
        renderer.update_scene(data, camera=camera)
        renderer.enable_segmentation_rendering()
        segmentation = renderer.render()
        renderer.disable_segmentation_rendering()
        renderer.enable_depth_rendering()
        depth = renderer.render()
        renderer.disable_depth_rendering()
        return depth, segmentation

    def frame(self, data: mujoco.MjData) -> np.ndarray:
        """The RGB image (H, W, 3) uint8 at the observation size."""
        renderer = self._renderer(self._image_size)
        renderer.update_scene(data, camera=self.camera_id)
        return renderer.render()

    def close(self) -> None:
        """Free the GL contexts."""
        for renderer in self._renderers.values():
            renderer.close()
        self._renderers.clear()
