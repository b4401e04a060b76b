"""TSDF fusion of depth images into a uniform voxel cube, in the form VGN was trained on.

VGN's training volumes (ethz-asl/vgn, built with Open3D's UniformTSDFVolume) are a 0.3 m cube of
40^3 voxels, truncation 4 voxels (3 cm); each voxel, at its centre, holds the running mean over
the views of min(1, d / truncation), d being the signed distance along the camera ray from the
voxel to the observed surface (positive in front of it), updated where d > -truncation. The
network reads (tsdf + 1) / 2 where a view updated the voxel and -0.98 <= tsdf < 0.98, else 0:
0.5 on surfaces, above it in front, below it behind, 0 in free space far from surfaces and where
nothing was seen. Written here in numpy (64k voxels, a projection per view: about a millisecond
each) rather than with Open3D, a large dependency for these few lines.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from icub_grasp_env.planning.pointcloud import depth_to_points

TRUNCATION_VOXELS = 4
GRID_LIMIT = 0.98  # |tsdf| at or above which a voxel reads 0 (Open3D's voxel extraction)


@dataclass(frozen=True)
class DepthView:
    """A depth image and its camera, MuJoCo conventions (`planning.pointcloud.depth_to_points`).

    `depth` (H, W): distance along the view axis (m); `valid` (H, W): the pixels to fuse (others
    are skipped as if unseen); `object_mask` (H, W): the valid pixels that show the object to
    grasp; `fovy_deg`: vertical field of view; `position` (3,), `rotation` (3, 3): the camera's
    world pose, looking along its -z axis with +y up.
    """

    depth: np.ndarray
    valid: np.ndarray
    object_mask: np.ndarray
    fovy_deg: float
    position: np.ndarray
    rotation: np.ndarray

    def object_points(self) -> np.ndarray:
        """World points (N, 3) of the object's pixels."""
        return depth_to_points(
            self.depth, self.object_mask, self.fovy_deg, self.position, self.rotation
        )


class TSDFVolume:
    """An axis-aligned cube: lower corner `origin` (world, m), side `size`, resolution^3 voxels."""

    def __init__(self, origin: np.ndarray, size: float = 0.3, resolution: int = 40):
        self.origin = np.asarray(origin, dtype=np.float64).reshape(3)
        self.size, self.resolution = float(size), int(resolution)
        self.voxel_size = self.size / self.resolution
        self.truncation = TRUNCATION_VOXELS * self.voxel_size
        shape = (self.resolution,) * 3
        self.tsdf = np.zeros(shape, dtype=np.float32)
        self.weight = np.zeros(shape, dtype=np.float32)
        index = np.indices(shape).reshape(3, -1).T
        self._centres = self.origin + (index + 0.5) * self.voxel_size  # (R^3, 3), C order

    def integrate(self, view: DepthView) -> None:
        """Fuse one depth image: the running mean of the truncated ray distance per voxel."""
        height, width = view.depth.shape
        focal = 0.5 * height / np.tan(0.5 * np.deg2rad(view.fovy_deg))
        local = (self._centres - view.position) @ np.asarray(view.rotation).reshape(3, 3)
        ahead = -local[:, 2]  # distance along the view axis
        seen = np.flatnonzero(ahead > 1e-6)
        x, y, z = local[seen, 0] / ahead[seen], local[seen, 1] / ahead[seen], ahead[seen]
        cols = np.floor(x * focal + 0.5 * width).astype(np.int64)
        rows = np.floor(-y * focal + 0.5 * height).astype(np.int64)
        inside = (cols >= 0) & (cols < width) & (rows >= 0) & (rows < height)
        seen, x, y, z = seen[inside], x[inside], y[inside], z[inside]
        rows, cols = rows[inside], cols[inside]
        keep = view.valid[rows, cols]
        seen, x, y, z = seen[keep], x[keep], y[keep], z[keep]
        depth = view.depth[rows[keep], cols[keep]]
        sdf = (depth - z) * np.sqrt(1.0 + x**2 + y**2)  # along the ray, not the view axis
        near = sdf > -self.truncation
        seen, value = seen[near], np.minimum(1.0, sdf[near] / self.truncation)
        tsdf, weight = self.tsdf.reshape(-1), self.weight.reshape(-1)
        tsdf[seen] = (tsdf[seen] * weight[seen] + value) / (weight[seen] + 1.0)
        weight[seen] += 1.0

    def grid(self) -> np.ndarray:
        """The network's input (R, R, R) float32: (tsdf + 1) / 2 near surfaces, 0 elsewhere."""
        near = (self.weight > 0) & (self.tsdf >= -GRID_LIMIT) & (self.tsdf < GRID_LIMIT)
        return np.where(near, 0.5 * (self.tsdf + 1.0), 0.0).astype(np.float32)

    def is_free(self, points: np.ndarray) -> np.ndarray:
        """True per point (N, 3) seen in front of every surface on average, or outside the cube.

        A voxel behind a surface (within the truncation) or never reached by a view's update
        (deep inside an object, occluded) is not free.
        """
        index = np.floor((np.asarray(points) - self.origin) / self.voxel_size).astype(np.int64)
        outside = np.any((index < 0) | (index >= self.resolution), axis=1)
        i, j, k = np.clip(index, 0, self.resolution - 1).T
        seen_free = (self.weight[i, j, k] > 0) & (self.tsdf[i, j, k] > 0)
        return outside | seen_free
