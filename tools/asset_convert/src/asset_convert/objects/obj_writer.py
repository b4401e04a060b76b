"""Write meshes as Wavefront OBJ that MuJoCo loads: positions, per-vertex UVs, triangles."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from asset_convert.atomic import write_text


def write_obj(
    path: Path, vertices: np.ndarray, faces: np.ndarray, uv: np.ndarray | None = None
) -> None:
    """Write one triangle mesh to `path` (atomically); `uv`: one texture coordinate per vertex."""
    out = io.StringIO()
    np.savetxt(out, vertices, fmt="v %.7f %.7f %.7f")
    if uv is not None:
        np.savetxt(out, uv, fmt="vt %.6f %.6f")
        idx = np.repeat(faces + 1, 2, axis=1)
        np.savetxt(out, idx, fmt="f %d/%d %d/%d %d/%d")
    else:
        np.savetxt(out, faces + 1, fmt="f %d %d %d")
    write_text(path, out.getvalue(), encoding="ascii")
