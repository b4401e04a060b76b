"""Collision decomposition fidelity: the measure on shapes with a known answer, and the bleach scan
converted by `asset-convert ycb` with its defaults keeps its handle recess open."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import trimesh
from asset_convert.cli import main as asset_convert
from asset_convert.objects.decompose import collision_fidelity
from asset_convert.objects.manifest import read_manifest
from asset_convert.objects.mesh_io import load_mesh
from asset_convert.objects.volume import merged
from asset_convert.objects.ycb_source import mesh_file

# The bleach bottle's handle is a recess 8.5 mm deep (3.3 ml of it > 5 mm from the scan). Parts
# either bridge it (CoACD threshold 0.1, one part: fill 0.99, the surface 8.5 mm off the scan;
# 0.05, three parts: one reaches across, fill 0.09, 6.0 mm) or leave it open (the ycb defaults,
# six parts: fill 0.00, 2.5 mm; tools/asset_convert/README.md). 0.05 lies below the half-bridged
# case; 4 mm is the concavity the defaults let a part keep; p99 3 mm leaves 1.2 mm of margin.
MAX_RECESS_FILL = 0.05
MAX_DEVIATION_MM = 4.0  # the largest distance of the parts' outer surface from the scan
MAX_P99_DEVIATION_MM = 3.0
MAX_PARTS = 16


def u_block() -> tuple[trimesh.Trimesh, list[trimesh.Trimesh]]:
    """A 60 x 40 x 30 mm U (a 20 mm wide, 25 mm deep slot) and its three exact convex pieces."""
    outline = np.array(
        [(0, 0), (2, 0), (4, 0), (6, 0), (6, 4), (4, 4), (4, 1.5), (2, 1.5), (2, 4), (0, 4)]
    )
    triangles = [(0, 1, 7), (0, 7, 8), (0, 8, 9), (1, 2, 6), (1, 6, 7), (2, 3, 4), (2, 4, 6)]
    solid = trimesh.creation.extrude_triangulation(0.01 * outline, [*triangles, (6, 4, 5)], 0.03)
    boxes = [((0, 0), (2, 4)), ((2, 0), (4, 1.5)), ((4, 0), (6, 4))]
    pieces = [
        trimesh.creation.box(bounds=0.01 * np.array([(x0, y0, 0), (x1, y1, 3)]))
        for (x0, y0), (x1, y1) in boxes
    ]
    return solid, pieces


def test_exact_pieces_fill_nothing_and_follow_the_surface() -> None:
    """Pieces that tile the U: no deviation (their shared faces are not outer surface), no fill."""
    solid, pieces = u_block()
    fidelity = collision_fidelity(solid, pieces, samples=4000, pitch=0.001)
    assert fidelity.deviation_max_mm < 0.01
    assert fidelity.concavity_fill == 0.0
    # the slot's room > 5 mm from its walls and floor: (20 - 10) x (25 - 5) x 30 mm = 6 ml
    assert fidelity.concavity_ml == pytest.approx(6.0, rel=0.1)


def test_a_hull_over_the_slot_fills_it_and_deviates_by_its_depth() -> None:
    """One hull over the U fills the slot and its lid lies 10 mm (half the slot) off the U."""
    solid, _ = u_block()
    fidelity = collision_fidelity(solid, [solid.convex_hull], samples=4000)
    assert fidelity.concavity_fill == 1.0
    assert fidelity.deviation_max_mm == pytest.approx(10.0, abs=0.5)
    assert fidelity.bulge_max_mm == pytest.approx(fidelity.deviation_max_mm)


def test_a_convex_object_has_no_concavity() -> None:
    """A box is its own hull: nothing to fill (None), and its hull does not deviate."""
    box = trimesh.creation.box((0.05, 0.03, 0.02))
    fidelity = collision_fidelity(box, [box.convex_hull], samples=2000)
    assert fidelity.concavity_fill is None and fidelity.concavity_ml == 0.0
    assert fidelity.deviation_max_mm < 0.01


@pytest.mark.slow
def test_bleach_scan_keeps_its_handle_recess_open(ycb_dir: Path, tmp_path: Path) -> None:
    """`asset-convert ycb` defaults on the bleach scan: few parts, near the scan, recess empty."""
    source = ycb_dir / "021_bleach_cleanser"
    library = tmp_path / "lib"
    assert asset_convert(["ycb", str(source), "--out", str(library)]) == 0
    entry = read_manifest(library)["bleach_cleanser"]
    assert 1 < entry["parts"] <= MAX_PARTS
    folder = library / "bleach_cleanser"
    parts = [
        trimesh.load(folder / f"collision_{k:03d}.obj", force="mesh") for k in range(entry["parts"])
    ]
    scan = merged(load_mesh(mesh_file(source)))
    scan.apply_transform(np.asarray(entry["to_object_frame"]))  # into the parts' frame
    fidelity = collision_fidelity(scan, parts)
    assert fidelity.concavity_ml > 1.0  # the recess is there to be measured
    assert fidelity.concavity_fill < MAX_RECESS_FILL
    assert fidelity.deviation_max_mm < MAX_DEVIATION_MM
    assert fidelity.deviation_p99_mm < MAX_P99_DEVIATION_MM
