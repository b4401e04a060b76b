"""TSDF fusion in VGN's form: truncated ray distances around surfaces, 0 elsewhere, free space."""

from __future__ import annotations

import numpy as np
from icub_grasp_env.planning.tsdf import DepthView, TSDFVolume

HEIGHT = 0.5  # m: a camera this high above the plane z = 0, looking straight down


def _looking_down(valid: np.ndarray | None = None) -> DepthView:
    """A 120 x 160 depth view of the plane z = 0 from (0, 0, HEIGHT), image up along +y."""
    depth = np.full((120, 160), HEIGHT)
    valid = np.ones(depth.shape, bool) if valid is None else valid
    return DepthView(depth, valid, valid, 60.0, np.array([0.0, 0.0, HEIGHT]), np.eye(3))


def _volume(*views: DepthView) -> TSDFVolume:
    volume = TSDFVolume(np.array([-0.15, -0.15, -0.05]))  # the plane 5 cm above the floor
    for view in views:
        volume.integrate(view)
    return volume


def test_voxels_near_the_plane_hold_the_truncated_distance_in_vgns_range():
    volume = _volume(_looking_down())
    grid = volume.grid()
    centres_z = volume.origin[2] + (np.arange(40) + 0.5) * volume.voxel_size
    column = grid[20, 20]  # the voxel column just off the camera's axis
    ray = np.sqrt(1.0 + 2 * (0.5 * volume.voxel_size / (HEIGHT - centres_z)) ** 2)
    expected = 0.5 * (np.clip(centres_z * ray / volume.truncation, -1.0, 1.0) + 1.0)
    near = np.abs(centres_z) < 0.98 * volume.truncation
    np.testing.assert_allclose(column[near], expected[near], atol=1e-5)
    assert volume.truncation == 4 * volume.voxel_size == 0.03
    assert np.all(column[~near] == 0.0)  # far in front (tsdf 1) and never reached behind: 0
    assert np.all((grid >= 0.0) & (grid <= 1.0))


def test_free_space_is_what_a_view_saw_in_front_of_a_surface():
    volume = _volume(_looking_down())
    points = np.array([[0.0, 0.0, 0.1], [0.0, 0.0, 0.006], [0.0, 0.0, -0.01], [0.0, 0.0, -0.04]])
    # by voxel (7.5 mm): the one of z = 6 mm has its centre above the plane, that of -1 cm below
    np.testing.assert_array_equal(volume.is_free(points), [True, True, False, False])
    assert volume.is_free(np.array([[0.5, 0.0, 0.0]]))[0]  # outside the cube: nothing known


def test_skipped_pixels_leave_their_voxels_unseen_and_views_average():
    left_only = np.zeros((120, 160), bool)
    left_only[:, :80] = True  # image x < 0 is world x < 0
    volume = _volume(_looking_down(left_only))
    assert volume.weight[5].any() and not volume.weight[34].any()
    twice = _volume(_looking_down(), _looking_down())
    np.testing.assert_allclose(twice.tsdf, _volume(_looking_down()).tsdf, atol=1e-6)
    assert twice.weight.max() == 2.0
