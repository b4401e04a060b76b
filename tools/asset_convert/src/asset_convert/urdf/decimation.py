"""Mesh decimation to a total face budget shared by all meshes in proportion to their size."""

from __future__ import annotations

import trimesh

MIN_FACES = 16  # no mesh is decimated below this many faces


def face_budget(counts: list[int], max_faces: int) -> list[int]:
    """Target faces per mesh: proportional shares of `max_faces`, never above a mesh's own count.

    Meshes whose share would fall below MIN_FACES keep min(count, MIN_FACES) faces and the rest of
    the budget is shared again among the others, so the total stays within budget where possible.
    """
    if max_faces < 1:
        raise ValueError("max_faces must be positive")
    targets = list(counts)
    free = [i for i, n in enumerate(counts) if n > MIN_FACES]
    budget = max_faces - sum(n for n in counts if n <= MIN_FACES)
    while free:
        ratio = max(budget, 0) / sum(counts[i] for i in free)
        if ratio >= 1.0:
            break
        floored = [i for i in free if counts[i] * ratio < MIN_FACES]
        if not floored:
            for i in free:
                targets[i] = int(counts[i] * ratio)
            break
        for i in floored:
            targets[i] = MIN_FACES
            budget -= MIN_FACES
        free = [i for i in free if i not in floored]
    return targets


def decimate(mesh: trimesh.Trimesh, target: int) -> trimesh.Trimesh:
    """`mesh` simplified by quadric decimation to about `target` faces (as is if already fewer)."""
    if len(mesh.faces) <= target:
        return mesh
    simplified = mesh.simplify_quadric_decimation(face_count=target)
    return simplified if len(simplified.faces) >= 4 else mesh
