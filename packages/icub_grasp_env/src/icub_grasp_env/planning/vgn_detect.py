"""VGN's grasp detection: from the network's volumes to parallel-jaw grasps, best first.

As ethz-asl/vgn (`VGN.predict` and `select_local_maxima` of the version that published the
weights): the quality volume is smoothed by a Gaussian (sigma 1 voxel, edges repeated); voxels
not within 2 voxels of the observed free side of a surface (dilating the voxels with TSDF input
above 0.5, never into those between 0.001 and 0.5, behind a surface) get quality 0; the grasps
are the local maxima of a 3^3 maximum filter above the threshold (0.9), ranked by quality, and
after them (`grid_step`) the voxels of every second index above the threshold, ranked too (that
version's `select_grid`: more positions and orientations to choose from for an arm that cannot
reach most of them). A
grasp at voxel (i, j, k) lies at origin + (i, j, k) * voxel_size (VGN's labels are grasp
positions rounded to voxel indices); its orientation is the predicted quaternion, x y z w. That
version trained its width head on a constant width (the gripper's 8 cm opening), so the width
is kept for reference only.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage
from scipy.spatial.transform import Rotation

QUALITY_THRESHOLD = 0.5
SMOOTHING_SIGMA = 1.0
NMS_SIZE = 3
SURFACE_BAND = 2  # voxels of dilation from the free side of surfaces


@dataclass(frozen=True)
class JawGrasp:
    """A parallel-jaw grasp in the world: the gripper frame and the predicted quality.

    VGN's gripper frame (the Franka hand): `position` is the palm centre between the fingers'
    bases, its z axis (`rotation[:, 2]`) the approach, from the palm towards the object, along
    which the fingers reach 5 cm; its y axis (`rotation[:, 1]`) the jaw's closing axis.
    """

    position: np.ndarray
    rotation: np.ndarray
    width: float
    quality: float

    @property
    def approach(self) -> np.ndarray:
        """The approach direction (3,), world."""
        return self.rotation[:, 2]

    @property
    def jaw_axis(self) -> np.ndarray:
        """The axis along which the jaws close (3,), world."""
        return self.rotation[:, 1]


def valid_voxels(grid: np.ndarray) -> np.ndarray:
    """Voxels close enough to the free side of an observed surface to hold a grasp."""
    outside = grid > 0.5
    inside = (grid > 1e-3) & (grid < 0.5)
    return ndimage.binary_dilation(outside, iterations=SURFACE_BAND, mask=~inside)


def detect_grasps(
    grid: np.ndarray,
    quality: np.ndarray,
    rotation: np.ndarray,
    width: np.ndarray,
    origin: np.ndarray,
    voxel_size: float,
    threshold: float = QUALITY_THRESHOLD,
    grid_step: int | None = None,
) -> list[JawGrasp]:
    """Grasps from the network outputs (R^3 quality, 4 x R^3 quaternions, R^3 width in voxels):
    the local maxima best first, then, with `grid_step`, the other voxels of that step."""
    smooth = ndimage.gaussian_filter(quality, SMOOTHING_SIGMA, mode="nearest")
    smooth[~valid_voxels(grid)] = 0.0
    above = smooth > threshold
    peaks = above & (smooth == ndimage.maximum_filter(smooth, size=NMS_SIZE))
    groups = [peaks]
    if grid_step is not None:
        on_grid = np.zeros_like(above)
        on_grid[::grid_step, ::grid_step, ::grid_step] = True
        groups.append(above & on_grid & ~peaks)
    index = np.concatenate(
        [
            found[np.argsort(-smooth[tuple(found.T)], kind="stable")]
            for found in (np.argwhere(group) for group in groups)
        ]
    )
    if len(index) == 0:
        return []
    i, j, k = index.T
    rotations = Rotation.from_quat(rotation[:, i, j, k].T).as_matrix()
    positions = np.asarray(origin, dtype=np.float64) + index * voxel_size
    return [
        JawGrasp(positions[n], rotations[n], float(width[i[n], j[n], k[n]] * voxel_size), float(q))
        for n, q in enumerate(smooth[i, j, k])
    ]
