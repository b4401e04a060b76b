"""Collision geometry: CoACD convex decomposition, its options record, and how far it is from the
mesh it stands for (surface deviation in mm, concavities it fills)."""

from __future__ import annotations

from dataclasses import dataclass

import coacd
import numpy as np
import trimesh
from scipy.spatial import Delaunay


@dataclass(frozen=True)
class CollisionOptions:
    """CoACD settings. These defaults serve the built-in and `mesh` / `mso` objects; scans use
    SCAN_COLLISION (see tools/asset_convert/README.md, "Object collision decomposition")."""

    threshold: float = 0.1  # concavity allowed per part; lower = more, tighter parts, slower
    max_parts: int = 8  # cap on convex parts (CoACD merges beyond it)
    resolution: int = 30  # CoACD manifold pre-processing voxel resolution
    seed: int = 0
    # True: `threshold` is a depth in metres, the same on every object; False: CoACD's own unit,
    # a fraction of half the object's longest side (0.1 is 12.5 mm on the 25 cm bleach bottle)
    in_metres: bool = False
    mcts_iterations: int = 150  # CoACD's cut search: iterations and child nodes per step
    mcts_nodes: int = 20


@dataclass(frozen=True)
class Fidelity:
    """How closely convex parts follow a mesh (see `collision_fidelity`)."""

    deviation_mean_mm: float  # mean distance of the parts' outer surface from the mesh surface
    deviation_p99_mm: float  # its 99th percentile
    deviation_max_mm: float  # its maximum over the samples
    bulge_max_mm: float  # the largest of those distances where the parts lie outside the mesh
    concavity_ml: float  # volume of the mesh's concavities at > clearance from its surface
    concavity_fill: float | None  # fraction of that volume inside a part (None: no concavity)


# Scans (YCB): a concavity deeper than 4 mm gets parts of its own whatever the object's size, so
# the bleach bottle's handle recess (8.5 mm deep) stays open; at most 16 parts; voxel
# pre-processing (non-manifold scans only) at 30; a cut search of 60 x 10 instead of 150 x 20
# (as many parts, as close, in half the time). Chosen on the seven YCB scans with
# benchmarks/decomposition_fidelity.py: the table is in tools/asset_convert/README.md.
SCAN_COLLISION = CollisionOptions(
    threshold=0.004, max_parts=16, resolution=30, in_metres=True, mcts_iterations=60, mcts_nodes=10
)

SURFACE_SAMPLES = 20_000  # points on the parts' outer surface for the deviation
GRID_PITCH = 0.002  # m: spacing of the grid probing the concavities
CLEARANCE = 0.005  # m: a concavity point this far from the mesh has room for a 10 mm probe
SEAM_TOL = 5e-4  # m: a surface point inside another part or this close to it is not outer


def decompose(solid: trimesh.Trimesh, options: CollisionOptions) -> list[trimesh.Trimesh]:
    """Convex parts covering `solid`; a convex input is its own single part (CoACD not needed)."""
    if solid.is_watertight and solid.is_convex:
        return [solid.convex_hull]
    coacd.set_log_level("error")
    parts = coacd.run_coacd(
        coacd.Mesh(np.asarray(solid.vertices), np.asarray(solid.faces)),
        threshold=coacd_threshold(solid, options),
        max_convex_hull=options.max_parts,
        preprocess_resolution=options.resolution,
        seed=options.seed,
        mcts_iterations=options.mcts_iterations,
        mcts_nodes=options.mcts_nodes,
    )
    return [trimesh.Trimesh(v, f).convex_hull for v, f in parts]


def coacd_threshold(solid: trimesh.Trimesh, options: CollisionOptions) -> float:
    """The threshold in CoACD's units, which scale the mesh's longest bounding-box side to 2."""
    if not options.in_metres:
        return options.threshold
    return min(1.0, 2.0 * options.threshold / float(np.ptp(solid.vertices, axis=0).max()))


def inside_parts(parts: list[trimesh.Trimesh], points: np.ndarray, tol: float = 0.0) -> np.ndarray:
    """Per point: whether it lies inside some convex part (within `tol` m of its faces' planes)."""
    points = np.asarray(points, dtype=float)
    inside = np.zeros(len(points), dtype=bool)
    for part in parts:
        normals = part.face_normals
        offsets = np.einsum("ij,ij->i", normals, part.triangles[:, 0])
        inside |= np.all(points @ normals.T - offsets <= tol, axis=1)
    return inside


def collision_fidelity(
    solid: trimesh.Trimesh,
    parts: list[trimesh.Trimesh],
    samples: int = SURFACE_SAMPLES,
    pitch: float = GRID_PITCH,
    clearance: float = CLEARANCE,
    seed: int = 0,
) -> Fidelity:
    """Compare convex `parts` with the closed mesh `solid` they approximate (same frame, metres).

    Deviation: `samples` points spread over the parts' surfaces by area, those buried in another
    part (not on the outer surface of the union) dropped; each one's distance to `solid`'s surface.
    Concavities: a grid of `pitch` over the mesh's convex hull; its points outside the mesh and more
    than `clearance` from its surface are the room a finger could use (the bleach handle's recess,
    the mustard bottle's waist); `concavity_fill` is the share of them inside a part.
    """
    rng = np.random.default_rng(seed)
    areas = np.array([part.area for part in parts])
    counts = np.maximum(1, np.round(samples * areas / areas.sum()).astype(int))
    outer = []
    for k, (part, count) in enumerate(zip(parts, counts, strict=True)):
        points, _ = trimesh.sample.sample_surface(part, int(count), seed=rng)
        others = [p for j, p in enumerate(parts) if j != k]
        outer.append(points[~inside_parts(others, points, SEAM_TOL)] if others else points)
    points = np.concatenate(outer)
    _, distance, _ = trimesh.proximity.closest_point(solid, points)
    outside = ~solid.contains(points)
    distance_mm = 1000.0 * distance

    grid = _hull_grid(solid, pitch)
    free = grid[~solid.contains(grid)] if len(grid) else grid
    deep = free
    if len(free):
        _, depth, _ = trimesh.proximity.closest_point(solid, free)
        deep = free[depth > clearance]
    fill = float(inside_parts(parts, deep).mean()) if len(deep) else None
    return Fidelity(
        deviation_mean_mm=float(distance_mm.mean()),
        deviation_p99_mm=float(np.percentile(distance_mm, 99)),
        deviation_max_mm=float(distance_mm.max()),
        bulge_max_mm=float(distance_mm[outside].max()) if outside.any() else 0.0,
        concavity_ml=len(deep) * pitch**3 * 1e6,
        concavity_fill=fill,
    )


def _hull_grid(solid: trimesh.Trimesh, pitch: float) -> np.ndarray:
    """The points of a `pitch` grid (cell centres over the bounds) inside `solid`'s convex hull."""
    low, high = solid.bounds
    axes = [np.arange(lo + pitch / 2, hi, pitch) for lo, hi in zip(low, high, strict=True)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    hull = Delaunay(np.asarray(solid.convex_hull.vertices))
    return grid[hull.find_simplex(grid) >= 0]
