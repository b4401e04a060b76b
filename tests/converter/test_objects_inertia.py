"""Mass properties against closed-form values: one box, and a box split into two parts."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from asset_convert.objects.inertia import mass_properties


def box_inertia(mass: float, x: float, y: float, z: float) -> np.ndarray:
    """The inertia tensor of a solid box about its centre."""
    return mass / 12 * np.diag([y * y + z * z, x * x + z * z, x * x + y * y])


def test_box_inertia_matches_closed_form() -> None:
    """A 0.1 x 0.2 x 0.3 m box of 0.5 kg, moved off the origin."""
    box = trimesh.creation.box((0.1, 0.2, 0.3))
    box.apply_translation([0.05, -0.02, 0.4])
    props = mass_properties([box], 0.5)
    assert props.com == pytest.approx([0.05, -0.02, 0.4])
    assert props.inertia == pytest.approx(box_inertia(0.5, 0.1, 0.2, 0.3), rel=1e-9, abs=1e-12)


def test_two_parts_combine_by_parallel_axes() -> None:
    """Two 0.1 m cubes side by side have the mass properties of one 0.2 x 0.1 x 0.1 box."""
    left = trimesh.creation.box((0.1, 0.1, 0.1))
    left.apply_translation([-0.05, 0, 0])
    right = trimesh.creation.box((0.1, 0.1, 0.1))
    right.apply_translation([0.05, 0, 0])
    props = mass_properties([left, right], 2.0)
    assert props.com == pytest.approx([0, 0, 0], abs=1e-12)
    assert props.inertia == pytest.approx(box_inertia(2.0, 0.2, 0.1, 0.1), rel=1e-9, abs=1e-12)
