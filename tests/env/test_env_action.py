"""The 15-D action mapping (docs/task.md section 4) and the yaw/pitch/roll conversions."""

from __future__ import annotations

import numpy as np
import pytest
from icub_grasp_env.envs.action import ActionMapping, action_scales
from icub_grasp_env.envs.pose import cartesian_pose, matrix_to_ypr, ypr_to_matrix, ypr_to_quat
from icub_grasp_env.errors import InvalidActionError
from icub_grasp_env.robot.spec_tables import HAND_MOTORS

NAMES = [m.name for m in HAND_MOTORS]
LOW = np.array([m.lower for m in HAND_MOTORS])
HIGH = np.array([m.upper for m in HAND_MOTORS])


def test_action_scales_follow_the_spec():
    scales = action_scales(HAND_MOTORS)
    assert scales.shape == (15,)
    np.testing.assert_allclose(scales[:3], 0.002)
    np.testing.assert_allclose(scales[3:6], 0.01)
    np.testing.assert_allclose(scales[6:14], 0.2)
    assert NAMES[-1] == "r_pinky" and scales[14] == pytest.approx(0.4)


def test_scale_clips_to_unit_box():
    mapping = ActionMapping(HAND_MOTORS, LOW, HIGH)
    scaled = mapping.scale(np.full(15, 3.0))
    np.testing.assert_allclose(scaled, mapping.scales)


def test_finger_targets_add_to_current_positions_and_clip_to_range():
    mapping = ActionMapping(HAND_MOTORS, LOW, HIGH)
    current = np.full(9, 0.05)
    action = np.zeros(15)
    action[6] = 0.5  # +0.1 rad
    action[7] = -1.0  # -0.2 rad: clipped to the lower limit 0
    action[14] = 1.0  # pinky +0.4
    targets = mapping.finger_targets(mapping.scale(action), current)
    assert targets[0] == pytest.approx(0.15)
    assert targets[1] == 0.0
    assert targets[8] == pytest.approx(0.45)
    near_top = HIGH - 0.01
    assert np.all(mapping.finger_targets(mapping.scale(np.ones(15)), near_top) == HIGH)


@pytest.mark.parametrize(
    ("action", "message"),
    [
        (np.r_[np.zeros(7), np.nan, np.zeros(7)], "action entry 7 (r_thumb_oppose) is nan:"),
        (np.r_[np.zeros(14), -np.inf], "action entry 14 (r_pinky) is -inf:"),
        (np.r_[np.inf, np.zeros(13), np.nan], "action entry 0 (x) is inf (and 1 more):"),
        (np.zeros(14), "action of shape (14,): expected shape (15,)"),
        (np.zeros((1, 15)), "action of shape (1, 15): expected shape (15,) (one env's action"),
        ("fifteen", "action of type str cannot be read as numbers; expected an array of shape"),
    ],
)
def test_a_non_finite_or_misshapen_action_is_a_one_line_value_error(action, message):
    mapping = ActionMapping(HAND_MOTORS, LOW, HIGH)
    with pytest.raises(InvalidActionError) as error:
        mapping.scale(action)
    assert isinstance(error.value, ValueError)  # the Gymnasium convention
    assert message in str(error.value) and "\n" not in str(error.value)


def test_normalise_inverts_scale_within_one_step():
    mapping = ActionMapping(HAND_MOTORS, LOW, HIGH)
    action = np.linspace(-0.9, 0.9, 15)
    scaled = mapping.scale(action)
    np.testing.assert_allclose(mapping.normalise(scaled[:6], scaled[6:]), action)
    assert mapping.normalise(np.array([0.01, 0, 0, 0, 0, 0]), np.zeros(9))[0] == 1.0


@pytest.mark.parametrize("ypr", [(0.3, -0.4, 1.2), (-2.5, 1.2, -0.3), (3.0, 0.0, 3.0)])
def test_ypr_round_trip(ypr):
    rot = ypr_to_matrix(np.array(ypr))
    np.testing.assert_allclose(rot @ rot.T, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(matrix_to_ypr(rot), ypr, atol=1e-12)


def test_ypr_is_intrinsic_zyx():
    yaw = ypr_to_matrix(np.array([np.pi / 2, 0.0, 0.0]))
    np.testing.assert_allclose(yaw @ [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], atol=1e-12)
    pitch = ypr_to_matrix(np.array([0.0, np.pi / 2, 0.0]))
    np.testing.assert_allclose(pitch @ [1.0, 0.0, 0.0], [0.0, 0.0, -1.0], atol=1e-12)


def test_cartesian_pose_is_the_position_then_yaw_pitch_roll():
    rot = ypr_to_matrix(np.array([0.3, -0.4, 1.2]))
    pos = np.array([0.1, -0.2, 0.9])
    pose = cartesian_pose(pos, rot.reshape(9))
    np.testing.assert_array_equal(pose, np.concatenate([pos, matrix_to_ypr(rot)]))
    assert pose.dtype == np.float64


def test_ypr_to_quat_writes_into_out():
    ypr = np.array([0.3, -0.4, 1.2])
    out = np.zeros(4)
    assert ypr_to_quat(ypr, out=out) is out
    np.testing.assert_array_equal(out, ypr_to_quat(list(ypr)))
    w, x, y, z = out
    rot = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )
    np.testing.assert_allclose(rot, ypr_to_matrix(ypr), atol=1e-12)
