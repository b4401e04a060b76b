"""The env's render(): an offscreen RGB image from a camera facing the robot, or MuJoCo's viewer."""

from __future__ import annotations

import mujoco
import numpy as np

from icub_grasp_env.envs.camera import offscreen_renderer

RENDER_SIZE = (480, 640)  # (height, width) of "rgb_array" frames
LOOKAT = (-0.3, 0.1, 1.0)  # the placement area, seen from in front of the robot
DISTANCE, AZIMUTH, ELEVATION = 1.3, 200.0, -25.0


class SceneViewer:
    """Renders one model in "rgb_array" (offscreen) or "human" (passive viewer window) mode."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, mode: str):
        self.mode = mode
        self._camera = mujoco.MjvCamera()
        self._camera.lookat[:] = LOOKAT
        self._camera.distance, self._camera.azimuth = DISTANCE, AZIMUTH
        self._camera.elevation = ELEVATION
        if mode == "rgb_array":
            self._renderer = offscreen_renderer(model, RENDER_SIZE)
        else:
            from mujoco import viewer  # needs a display: imported only for "human"

            self._window = viewer.launch_passive(model, data)

    def render(self, data: mujoco.MjData) -> np.ndarray | None:
        """The frame (H, W, 3) uint8 in "rgb_array" mode; None after refreshing the window."""
        if self.mode == "rgb_array":
            self._renderer.update_scene(data, camera=self._camera)
            return self._renderer.render()
        self._window.sync()
        return None

    def close(self) -> None:
        """Free the GL context or close the window."""
        if self.mode == "rgb_array":
            self._renderer.close()
        else:
            self._window.close()
