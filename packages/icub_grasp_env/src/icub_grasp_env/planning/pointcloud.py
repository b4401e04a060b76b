"""Object point clouds from a MuJoCo camera's depth and segmentation images."""

from __future__ import annotations

import mujoco
import numpy as np


def segmentation_mask(seg_image: np.ndarray, geom_ids: np.ndarray | list[int]) -> np.ndarray:
    """Boolean (H, W) mask of the pixels showing one of `geom_ids`.

    `seg_image` is what `mujoco.Renderer` returns with segmentation rendering on: (H, W, 2) holding
    (object id, object type) per pixel; only pixels of type mjOBJ_GEOM count.
    """
    seg_image = np.asarray(seg_image)
    if seg_image.ndim != 3 or seg_image.shape[2] != 2:
        raise ValueError(
            f"seg_image must have shape (H, W, 2) (object id, object type), got {seg_image.shape}; "
            "render it with renderer.enable_segmentation_rendering()"
        )
    is_geom = seg_image[..., 1] == int(mujoco.mjtObj.mjOBJ_GEOM)
    return is_geom & np.isin(seg_image[..., 0], np.asarray(geom_ids, dtype=int))


def depth_to_points(
    depth: np.ndarray,
    mask: np.ndarray,
    fovy_deg: float,
    cam_pos: np.ndarray,
    cam_xmat: np.ndarray,
) -> np.ndarray:
    """World points (N, 3) of the masked pixels of a MuJoCo depth image.

    `depth` (H, W) is the distance along the camera's view axis in metres (as `mujoco.Renderer`
    returns it with depth rendering on); `fovy_deg` the camera's vertical field of view;
    `cam_pos`, `cam_xmat` its world position and orientation (`data.cam_xpos[i]`,
    `data.cam_xmat[i]`). MuJoCo cameras look along their -z axis with +y up, and image row 0 is
    the top of the picture; pixel centres sit at half-integer coordinates.
    """
    depth = np.asarray(depth, dtype=float)
    mask = np.asarray(mask, dtype=bool)
    if depth.ndim != 2 or mask.shape != depth.shape:
        raise ValueError(
            f"depth must be (H, W) and mask the same shape, got {depth.shape} and {mask.shape}"
        )
    if not 0.0 < fovy_deg < 180.0:
        raise ValueError(f"fovy_deg must be in (0, 180) degrees, got {fovy_deg}")
    height, width = depth.shape
    focal = 0.5 * height / np.tan(0.5 * np.deg2rad(fovy_deg))
    rows, cols = np.nonzero(mask)
    z = depth[rows, cols]
    cam_points = np.stack(
        [
            (cols + 0.5 - 0.5 * width) / focal * z,
            -(rows + 0.5 - 0.5 * height) / focal * z,
            -z,
        ],
        axis=1,
    )
    rot = np.asarray(cam_xmat, dtype=float).reshape(3, 3)
    return cam_points @ rot.T + np.asarray(cam_pos, dtype=float).reshape(3)
