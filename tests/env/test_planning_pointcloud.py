"""Depth + segmentation images of a MuJoCo camera to world points on the true object surface."""

from __future__ import annotations

import numpy as np
import pytest
from camera_images import render_depth_and_segmentation
from icub_grasp_env.planning import depth_to_points, segmentation_mask

SCENE = """
<mujoco>
  <compiler angle="radian"/>
  <visual><quality shadowsize="0"/><map znear="0.01" zfar="10"/></visual>
  <worldbody>
    <camera name="eye" pos="0.3 -0.4 0.5" xyaxes="0.8 0.6 0 -0.3 0.4 0.8" fovy="42.46"/>
    <geom name="floor" type="plane" size="2 2 0.1" pos="0 0 -0.3"/>
    <geom name="ball" type="sphere" size="0.07" pos="0.02 0.01 0.03"/>
    <geom name="brick" type="box" size="0.05 0.03 0.04" pos="-0.12 0.05 0.0" euler="0.2 0.3 0.5"/>
  </worldbody>
</mujoco>
"""


@pytest.fixture(scope="module")
def rendered():
    """Model, data, depth and segmentation images of the test scene (skips without GL)."""
    return render_depth_and_segmentation(SCENE, "eye")


def _points(rendered, geom: str) -> np.ndarray:
    """World points of one geom's pixels."""
    model, data, depth, seg = rendered
    mask = segmentation_mask(seg, [model.geom(geom).id])
    cam = model.camera("eye").id
    return depth_to_points(depth, mask, model.cam_fovy[cam], data.cam_xpos[cam], data.cam_xmat[cam])


def test_sphere_points_lie_on_its_surface(rendered) -> None:
    model, data = rendered[0], rendered[1]
    points = _points(rendered, "ball")
    assert len(points) > 500
    radius = np.linalg.norm(points - data.geom_xpos[model.geom("ball").id], axis=1)
    np.testing.assert_allclose(radius, 0.07, atol=0.002)


def test_box_points_lie_on_its_surface(rendered) -> None:
    model, data = rendered[0], rendered[1]
    gid = model.geom("brick").id
    points = _points(rendered, "brick")
    assert len(points) > 200
    local = (points - data.geom_xpos[gid]) @ data.geom_xmat[gid].reshape(3, 3)
    # on a box surface the largest |coordinate| - half size is zero
    np.testing.assert_allclose(
        np.max(np.abs(local) - model.geom_size[gid], axis=1), 0.0, atol=0.002
    )


def test_masks_of_different_geoms_are_disjoint(rendered) -> None:
    model, seg = rendered[0], rendered[3]
    ball = segmentation_mask(seg, [model.geom("ball").id])
    brick = segmentation_mask(seg, [model.geom("brick").id])
    both = segmentation_mask(seg, [model.geom("ball").id, model.geom("brick").id])
    assert ball.any() and brick.any() and not (ball & brick).any()
    np.testing.assert_array_equal(both, ball | brick)


def test_pixel_geometry_without_rendering() -> None:
    # fovy 90 deg on 2x2 pixels: focal 1 px, pixel centres at +-0.5 px, a 2 m flat wall
    depth = np.full((2, 2), 2.0)
    points = depth_to_points(depth, np.ones((2, 2), bool), 90.0, np.zeros(3), np.eye(3))
    expected = [[-1.0, 1.0, -2.0], [1.0, 1.0, -2.0], [-1.0, -1.0, -2.0], [1.0, -1.0, -2.0]]
    np.testing.assert_allclose(points, expected)  # row 0 is the top (+y), columns go +x
    # a camera at (1, 2, 3) looking along world +x, up +z: its left is +y
    xmat = np.array([[0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])  # columns: cam x, y, z
    turned = depth_to_points(depth, np.eye(2, dtype=bool), 90.0, [1.0, 2.0, 3.0], xmat.ravel())
    np.testing.assert_allclose(turned, [[3.0, 3.0, 4.0], [3.0, 1.0, 2.0]])  # top left, bottom right


@pytest.mark.parametrize(
    ("depth", "mask", "fovy", "message"),
    [
        (np.ones((4, 4)), np.ones((4, 3), bool), 45.0, "same shape"),
        (np.ones((4, 4)), np.ones((4, 4), bool), 0.0, "fovy_deg"),
    ],
)
def test_bad_images_are_rejected(depth, mask, fovy, message) -> None:
    with pytest.raises(ValueError, match=message):
        depth_to_points(depth, mask, fovy, np.zeros(3), np.eye(3))


def test_segmentation_mask_needs_id_and_type_channels() -> None:
    with pytest.raises(ValueError, match=r"\(H, W, 2\)"):
        segmentation_mask(np.zeros((4, 4)), [0])
