"""VGN on a TSDF of a known box: finite outputs, unit quaternions, and grasps on the box that
close across its short side (the published weights; skipped without them)."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from camera_images import render_depth_and_segmentation
from icub_grasp_env.planning import segmentation_mask
from icub_grasp_env.planning.tsdf import DepthView, TSDFVolume
from icub_grasp_env.planning.vgn_detect import detect_grasps
from icub_grasp_env.planning.vgn_net import load_vgn

HALF = np.array([0.025, 0.045, 0.06])  # the box: 5 x 9 x 12 cm, standing on the table (z = 0)
YAW = 0.4
CENTRE = np.array([0.01, -0.02, HALF[2]])
FINGER_DEPTH = 0.05  # VGN's (Franka) fingers reach 5 cm along the approach from its grasp point
EYES = (np.array([0.30, 0.05, 0.30]), np.array([0.0, -0.33, 0.33]))  # head-like: 0.4 m, 45 deg


def _camera(eye: np.ndarray) -> str:
    """An MJCF camera at `eye` looking at the box (x right, y up in the image)."""
    forward = CENTRE - eye
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    axes = " ".join(f"{v:.6f}" for v in (*right, *up))
    return f'<camera pos="{eye[0]} {eye[1]} {eye[2]}" xyaxes="{axes}" fovy="42.46"/>'


def _scene(eye: np.ndarray) -> str:
    return f"""
<mujoco>
  <visual><quality shadowsize="0"/><map znear="0.01" zfar="10"/></visual>
  <worldbody>
    {_camera(eye).replace("<camera", '<camera name="eye"')}
    <geom name="table" type="box" size="0.5 0.5 0.05" pos="0 0 -0.05"/>
    <geom name="box" type="box" size="{HALF[0]} {HALF[1]} {HALF[2]}"
          pos="{CENTRE[0]} {CENTRE[1]} {CENTRE[2]}" euler="0 0 {YAW}"/>
  </worldbody>
</mujoco>
"""


def _view(eye: np.ndarray) -> DepthView:
    model, data, depth, seg = render_depth_and_segmentation(_scene(eye), "eye", (480, 640))
    cam = model.camera("eye").id
    valid = segmentation_mask(seg, [model.geom("table").id, model.geom("box").id])
    target = segmentation_mask(seg, [model.geom("box").id])
    pose = (data.cam_xpos[cam].copy(), data.cam_xmat[cam].reshape(3, 3).copy())
    return DepthView(depth, valid, target, float(model.cam_fovy[cam]), *pose)


def _box_axes() -> np.ndarray:
    """The box's rotation (columns: its 5, 9 and 12 cm axes in the world)."""
    c, s = np.cos(YAW), np.sin(YAW)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _box_distance(points: np.ndarray) -> np.ndarray:
    """Signed distance (m) of world points from the box's surface (negative inside)."""
    q = np.abs((points - CENTRE) @ _box_axes()) - HALF
    return np.linalg.norm(np.maximum(q, 0.0), axis=1) + np.minimum(q.max(axis=1), 0.0)


@pytest.fixture(scope="module")
def outputs(vgn_weights):
    """The TSDF of the box from two head-like views, the network's outputs and the grasps."""
    origin = np.array([CENTRE[0] - 0.15, CENTRE[1] - 0.15, -0.05])  # the table 5 cm up
    volume = TSDFVolume(origin)
    for eye in EYES:
        volume.integrate(_view(eye))
    grid = volume.grid()
    with torch.inference_mode():
        quality, rotation, width = load_vgn(vgn_weights)(torch.from_numpy(grid)[None, None])
    quality, rotation, width = quality[0, 0].numpy(), rotation[0].numpy(), width[0, 0].numpy()
    grasps = detect_grasps(grid, quality, rotation, width, origin, volume.voxel_size)
    return quality, rotation, width, grasps


def test_the_outputs_are_finite_qualities_and_unit_quaternions(outputs):
    quality, rotation, width, _ = outputs
    assert np.all(np.isfinite(quality)) and np.all(np.isfinite(rotation))
    assert np.all(np.isfinite(width))
    assert quality.min() >= 0.0 and quality.max() <= 1.0
    np.testing.assert_allclose(np.linalg.norm(rotation, axis=0), 1.0, atol=1e-5)


def test_the_best_grasps_close_on_the_box_surface_across_its_short_side(outputs):
    grasps = outputs[3][:3]
    assert len(grasps) == 3
    for grasp in grasps:
        between_fingers = grasp.position + 0.5 * FINGER_DEPTH * grasp.approach
        assert abs(_box_distance(between_fingers[None])[0]) < 0.01
        across = np.abs(grasp.jaw_axis @ _box_axes())  # cosines with the box's axes
        assert np.argmax(across) == 0  # the jaws close on the faces of its 5 cm side
        assert across[0] > np.cos(np.deg2rad(35.0))  # measured: 22, 24 and 29 degrees off
