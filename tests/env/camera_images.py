"""Test helper: depth and segmentation images of one camera of a small MuJoCo scene."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest


def render_depth_and_segmentation(
    xml: str, camera: str, size: tuple[int, int] = (240, 320)
) -> tuple[mujoco.MjModel, mujoco.MjData, np.ndarray, np.ndarray]:
    """Model, data, depth (m) and segmentation images of `camera` (skips the test without GL)."""
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    try:
        renderer = mujoco.Renderer(model, *size)
    except Exception as error:  # no OpenGL context on this machine
        pytest.skip(f"offscreen rendering unavailable ({error}); set MUJOCO_GL=egl or osmesa")
    renderer.enable_depth_rendering()
    renderer.update_scene(data, camera=camera)
    depth = renderer.render().copy()
    renderer.disable_depth_rendering()
    renderer.enable_segmentation_rendering()
    renderer.update_scene(data, camera=camera)
    seg = renderer.render().copy()
    renderer.close()
    return model, data, depth, seg
