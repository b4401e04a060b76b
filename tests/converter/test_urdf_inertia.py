"""Repair of non-physical inertials and the warnings that name the link."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from asset_convert.urdf import convert_urdf
from asset_convert.urdf.inertia import (
    FALLBACK_MASS,
    Inertial,
    checked_link_inertial,
    merge_inertials,
    repair_inertia,
)
from urdf_samples import write_arm


def _is_physical(inertia: np.ndarray) -> bool:
    """Positive definite and satisfying the triangle inequality of principal moments."""
    moments = np.sort(np.linalg.eigvalsh(inertia))
    return bool(moments[0] > 0 and moments[0] + moments[1] >= moments[2] * (1 - 1e-9))


def test_triangle_violation_is_repaired_and_reported():
    rotation = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    bad = rotation @ np.diag([1e-3, 1e-3, 5e-3]) @ rotation.T
    fixed, warnings = repair_inertia(Inertial(1.0, np.zeros(3), bad), "forearm")
    assert _is_physical(fixed.inertia)
    assert warnings == [
        "link 'forearm': inertia violates the triangle inequality; smaller moments raised"
    ]
    assert np.linalg.eigvalsh(fixed.inertia).max() == pytest.approx(5e-3)


def test_indefinite_and_zero_inertias_are_repaired():
    indefinite = np.diag([-1e-4, 2e-3, 2e-3])
    fixed, warnings = repair_inertia(Inertial(1.0, np.zeros(3), indefinite), "palm")
    assert _is_physical(fixed.inertia) and "not positive definite" in warnings[0]
    fixed, warnings = repair_inertia(Inertial(0.5, np.zeros(3), np.zeros((3, 3))), "palm")
    assert _is_physical(fixed.inertia) and "zero inertia" in warnings[0]


def test_physical_inertia_is_left_alone():
    good = np.array([[2e-3, 1e-4, 0.0], [1e-4, 3e-3, 0.0], [0.0, 0.0, 4e-3]])
    fixed, warnings = repair_inertia(Inertial(1.0, np.zeros(3), good), "ok")
    assert warnings == [] and np.array_equal(fixed.inertia, good)


def test_massless_links_carry_no_inertial_and_negative_mass_warns():
    assert checked_link_inertial(0.0, np.eye(4), np.zeros((3, 3)), "frame") == (None, [])
    part, warnings = checked_link_inertial(-1.0, np.eye(4), np.eye(3), "broken")
    assert part is None and "'broken': mass -1 kg is not positive" in warnings[0]


def test_merge_applies_the_parallel_axis_theorem():
    a = Inertial(1.0, np.array([0.1, 0.0, 0.0]), np.eye(3) * 1e-3)
    b = Inertial(1.0, np.array([-0.1, 0.0, 0.0]), np.eye(3) * 1e-3)
    merged = merge_inertials([a, b])
    assert merged.mass == 2.0
    np.testing.assert_allclose(merged.com, 0.0, atol=1e-15)
    np.testing.assert_allclose(np.diag(merged.inertia), [2e-3, 2e-3 + 0.02, 2e-3 + 0.02])
    assert merge_inertials([]) is None


def test_conversion_fixes_bad_inertia_with_a_warning(tmp_path):
    urdf = write_arm(tmp_path, bad_inertia=True)
    result = convert_urdf(urdf, tmp_path / "out")
    assert any(w.startswith("link 'fore': inertia violates") for w in result.warnings)
    model = mujoco.MjModel.from_xml_path(str(result.mjcf_path))
    assert _is_physical(np.diag(model.body_inertia[model.body("fore").id]))
    assert "link 'fore': inertia violates" in (result.out_dir / "README.md").read_text()


def test_massless_moving_body_gets_a_fallback_mass(tmp_path):
    urdf = write_arm(tmp_path)
    text = urdf.read_text().replace(
        '<link name="finger">\n    <inertial><mass value="0.05"/>',
        '<link name="finger">\n    <inertial><mass value="0"/>',
    )
    urdf.write_text(text)
    result = convert_urdf(urdf, tmp_path / "out")
    model = mujoco.MjModel.from_xml_path(str(result.mjcf_path))
    assert model.body_mass[model.body("finger").id] == pytest.approx(FALLBACK_MASS)
    assert any("'finger': moving body without mass" in w for w in result.warnings)
