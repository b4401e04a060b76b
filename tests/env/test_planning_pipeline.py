"""Rendered head-camera view -> point cloud -> superquadric -> grasp pose, on a box on a table."""

from __future__ import annotations

import numpy as np
import pytest
from camera_images import render_depth_and_segmentation
from icub_grasp_env.planning import (
    DEFAULT_CONES,
    depth_to_points,
    fit_superquadric,
    plan_grasp,
    segmentation_mask,
)

TABLE = 0.95
HALF = np.array([0.024, 0.0465, 0.088])  # sugar-box-like half sizes (docs/task.md section 2)
SCENE = f"""
<mujoco>
  <visual><quality shadowsize="0"/><map znear="0.01" zfar="5"/></visual>
  <worldbody>
    <camera name="head" pos="-0.05 0 1.35" mode="targetbody" target="object" fovy="42.46"/>
    <geom name="table" type="box" size="0.5 1.0 0.05" pos="-0.68 0 0.9"/>
    <body name="object" pos="-0.35 -0.05 {TABLE + HALF[2]}" euler="0 0 30">
      <geom name="box" type="box" size="{HALF[0]} {HALF[1]} {HALF[2]}"/>
    </body>
  </worldbody>
</mujoco>
"""


@pytest.fixture(scope="module")
def cloud():
    """The box's world points seen by the head camera, and the box's true centre."""
    model, data, depth, seg = render_depth_and_segmentation(SCENE, "head")
    mask = segmentation_mask(seg, [model.geom("box").id])
    cam = model.camera("head").id
    points = depth_to_points(
        depth, mask, model.cam_fovy[cam], data.cam_xpos[cam], data.cam_xmat[cam]
    )
    return points, data.xpos[model.body("object").id].copy()


def test_rendered_box_gives_a_close_superquadric_and_a_feasible_grasp(cloud) -> None:
    points, centre = cloud
    assert len(points) > 1000
    fit = fit_superquadric(points, rng=np.random.default_rng(0))
    centre_error = np.linalg.norm(fit.center - centre)
    print(f"rendered box: centre error {1000 * centre_error:.1f} mm, sizes {fit.sizes.round(4)}")
    assert centre_error < 0.01
    np.testing.assert_allclose(np.sort(fit.sizes), np.sort(HALF), rtol=0.2)
    assert fit.e1 < 0.5 and fit.e2 < 0.5  # box-like
    grasp = plan_grasp(fit, table_height=TABLE)
    assert grasp is not None
    assert grasp.position[2] > TABLE + 0.01
    cos_to_axes = [grasp.approach @ np.asarray(c.axis) for c in DEFAULT_CONES]
    assert max(cos_to_axes) >= np.cos(np.radians(45.0)) - 1e-9
    # the true centre is within a centimetre of the hand's approach axis
    offset = grasp.rotation.T @ (centre - grasp.position)
    assert np.linalg.norm(offset[:2]) < 0.01
