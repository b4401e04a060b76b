"""The face budget: shared in proportion to mesh size and applied by quadric decimation."""

from __future__ import annotations

import mujoco
import pytest
from asset_convert.urdf import convert_urdf
from asset_convert.urdf.decimation import MIN_FACES, face_budget
from urdf_samples import write_arm


def test_budget_is_proportional_and_within_total():
    targets = face_budget([1000, 3000, 6000], 1000)
    assert targets == [100, 300, 600]


def test_budget_keeps_small_meshes_and_floors_tiny_shares():
    targets = face_budget([8, 100, 10_000], 500)
    assert targets[0] == 8  # already below the floor: kept whole
    assert targets[1] == MIN_FACES  # its share (~5) is floored
    assert sum(targets) <= 500 and targets[2] == 500 - 8 - MIN_FACES


def test_budget_larger_than_total_changes_nothing():
    assert face_budget([50, 60], 1000) == [50, 60]
    with pytest.raises(ValueError):
        face_budget([50], 0)


def test_decimation_reduces_faces_and_the_model_still_compiles(tmp_path):
    urdf = write_arm(tmp_path)
    full = convert_urdf(urdf, tmp_path / "full")
    small = convert_urdf(urdf, tmp_path / "small", max_faces=600)
    assert full.num_faces_in == full.num_faces_out == 2 * 1280  # one sphere at two scales
    assert small.num_faces_in == full.num_faces_in
    assert small.num_faces_out <= 600 and small.num_faces_out >= 400
    model = mujoco.MjModel.from_xml_path(str(small.mjcf_path))
    assert model.nmeshface == small.num_faces_out
    assert (
        "mesh faces out: " + str(small.num_faces_out) in (small.out_dir / "README.md").read_text()
    )
