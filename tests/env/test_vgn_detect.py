"""VGN's detection on synthetic volumes: smoothing, masking to the free side of surfaces,
threshold, non-maximum suppression, ranking, VGN's positions and x y z w quaternions."""

from __future__ import annotations

import numpy as np
from icub_grasp_env.planning.vgn_detect import detect_grasps, valid_voxels
from scipy.spatial.transform import Rotation

N = 40
VOXEL = 0.0075
ORIGIN = np.array([-0.3, 0.1, 0.9])


def _scene() -> np.ndarray:
    """A TSDF grid: a floor surface at k = 10 (free side above, 0.5 at it, behind below)."""
    grid = np.zeros((N, N, N), np.float32)
    grid[:, :, 6:10] = 0.3  # behind the surface, within the truncation
    grid[:, :, 10] = 0.5
    grid[:, :, 11:14] = 0.8  # in front
    return grid


def _bump(centre: tuple[int, int, int], height: float) -> np.ndarray:
    index = np.indices((N, N, N)).transpose(1, 2, 3, 0)
    return height * np.exp(-np.sum((index - np.array(centre)) ** 2, axis=-1) / 18.0)  # sigma 3


def test_grasps_are_the_ranked_maxima_on_the_free_side_of_surfaces():
    quality = _bump((8, 8, 12), 0.95) + _bump((30, 20, 12), 1.0) + _bump((20, 30, 25), 1.0)
    quaternion = Rotation.from_euler("z", 30, degrees=True).as_quat()  # x y z w
    rotation = np.broadcast_to(quaternion[:, None, None, None], (4, N, N, N)).copy()
    width = np.full((N, N, N), 8.0)
    grasps = detect_grasps(_scene(), quality, rotation, width, ORIGIN, VOXEL, threshold=0.7)
    # the bump far from any surface (k = 25) is masked; the other two, best first
    assert [g.position.round(6).tolist() for g in grasps] == [
        (ORIGIN + np.array([30, 20, 12]) * VOXEL).round(6).tolist(),
        (ORIGIN + np.array([8, 8, 12]) * VOXEL).round(6).tolist(),
    ]
    assert grasps[0].quality > grasps[1].quality > 0.7
    np.testing.assert_allclose(grasps[0].rotation, Rotation.from_quat(quaternion).as_matrix())
    assert grasps[0].width == 8.0 * VOXEL


def test_the_grid_adds_every_second_voxel_above_the_threshold_after_the_maxima():
    quality = _bump((20, 20, 12), 1.0)
    rotation = np.zeros((4, N, N, N))
    rotation[3] = 1.0
    grasps = detect_grasps(_scene(), quality, rotation, np.ones((N, N, N)), ORIGIN, VOXEL, 0.6, 2)
    index = np.round((np.array([g.position for g in grasps]) - ORIGIN) / VOXEL).astype(int)
    assert index[0].tolist() == [20, 20, 12]
    assert len(grasps) > 1 and np.all(index[1:] % 2 == 0)
    qualities = [g.quality for g in grasps[1:]]
    assert qualities == sorted(qualities, reverse=True) and min(qualities) > 0.6


def test_the_mask_keeps_two_voxels_of_the_free_side_and_nothing_behind():
    valid = valid_voxels(_scene())[0, 0]
    assert valid[11:16].all()  # the front band and 2 voxels beyond it
    assert not valid[:10].any() and not valid[16:].any()
