"""Reward terms and termination rules of ICubGrasp-v0 (docs/task.md section 5), hand-made states."""

from __future__ import annotations

import numpy as np
import pytest
from icub_grasp_env.envs.pose import ypr_to_matrix
from icub_grasp_env.envs.reward import (
    alignment_reward,
    approach_axis_distance,
    contact_reward,
    height_reward,
    step_reward,
)
from icub_grasp_env.envs.termination import TerminationRule, rule_for, tilt_angle, up_in_body


def test_contact_reward_is_the_change_in_touching_fingertips():
    assert contact_reward(3, 1) == 2.0
    assert contact_reward(0, 2) == -2.0


@pytest.mark.parametrize(
    ("change", "n", "touched_two", "expected"),
    [
        (0.001, 5, True, 1.0),  # 1 mm with 5 tips: 1000 x 0.001 x 5/5
        (0.001, 2, True, 0.4),  # scaled by n/5
        (0.001, 1, True, 0.0),  # gains need >= 2 tips
        (-0.001, 0, False, 0.0),  # losses ignored before 2 tips touched
        (-0.001, 0, True, -1.0),  # then counted in full, whatever touches now
    ],
)
def test_height_reward(change, n, touched_two, expected):
    assert height_reward(change, n, touched_two) == pytest.approx(expected)


def test_approach_axis_distance_is_the_xy_norm_in_the_hand_frame():
    rot = ypr_to_matrix(np.array([0.3, -0.2, 1.1]))
    pos = np.array([0.1, -0.2, 1.0])
    local = np.array([0.03, -0.04, 0.25])  # 5 cm from the axis, 25 cm along it
    point = pos + rot @ local
    assert approach_axis_distance(point, pos, rot.reshape(9)) == pytest.approx(0.05)


def test_approach_axis_distance_runs_through_the_axis_point():
    rot = ypr_to_matrix(np.array([0.3, -0.2, 1.1]))
    pos = np.array([0.1, -0.2, 1.0])
    axis_point = np.array([0.03, -0.03, 0.0])
    on_line = pos + rot @ np.array([0.03, -0.03, 0.2])
    assert approach_axis_distance(on_line, pos, rot.reshape(9), axis_point) == pytest.approx(0.0)
    off_line = pos + rot @ np.array([0.06, 0.01, 0.2])  # 3 cm, 4 cm off the line
    assert approach_axis_distance(off_line, pos, rot.reshape(9), axis_point) == pytest.approx(0.05)


def test_alignment_reward_until_two_fingers_touched():
    assert alignment_reward(0.05, 0.04, touched_two=False) == pytest.approx(1.0)
    assert alignment_reward(0.04, 0.05, touched_two=False) == pytest.approx(-1.0)
    assert alignment_reward(0.05, 0.04, touched_two=True) == 0.0


def _reward(**overrides):
    state = dict(
        n_contacts=3,
        prev_n_contacts=2,
        height_change=0.002,
        touched_two=True,
        axis_distance=0.01,
        prev_axis_distance=0.02,
        termination=None,
        truncated=False,
    )
    state.update(overrides)
    return step_reward(**state)


def test_step_reward_sums_the_shaping_terms():
    assert _reward() == pytest.approx(1.0 + 1000 * 0.002 * 3 / 5)
    before_two = _reward(n_contacts=1, prev_n_contacts=0, touched_two=False)
    assert before_two == pytest.approx(1.0 + 0.0 + 100 * 0.01)


def test_step_reward_outcomes():
    assert _reward(termination="success") == pytest.approx(_reward() + 1.0)
    assert _reward(termination="object_moved") == -1.0
    assert _reward(termination="object_fell") == -1.0
    assert _reward(truncated=True) == -1.0
    assert _reward(termination="ik_failure") == pytest.approx(_reward())


RULE = rule_for("mso", table_height=0.95)


@pytest.mark.parametrize(
    ("height", "tilt_deg", "ik_error", "expected"),
    [
        (1.05, 0.0, 0.0, None),
        (1.1501, 0.0, 0.0, "success"),
        (0.94, 0.0, 0.0, "object_fell"),
        (1.01, 0.0, 0.0, "object_moved"),  # 4 cm below its start: toppled
        (1.05, 86.0, 0.0, "object_moved"),
        (1.05, 80.0, 0.0, None),
        (1.05, 0.0, 0.031, "ik_failure"),
        (1.05, 0.0, 0.029, None),
    ],
)
def test_termination_reason(height, tilt_deg, ik_error, expected):
    assert RULE.reason(height, 1.05, np.deg2rad(tilt_deg), ik_error) == expected


@pytest.mark.parametrize("source", ["scan", "proxy", "procedural", "mesh", "file"])
def test_the_tilt_rule_is_for_mso_objects_only(source):
    rule = rule_for(source, table_height=0.95)
    assert rule.reason(1.05, 1.05, np.deg2rad(120.0), 0.0) is None
    assert rule.reason(1.01, 1.05, 0.0, 0.0) == "object_moved"
    assert isinstance(rule, TerminationRule)


def test_tilt_angle_ignores_yaw_and_measures_tipping():
    start = ypr_to_matrix(np.array([0.7, 0.0, 0.0]))
    yawed = ypr_to_matrix(np.array([2.0, 0.0, 0.0]))
    tipped = ypr_to_matrix(np.array([0.7, 0.0, np.pi / 2]))
    up = up_in_body(start)
    assert tilt_angle(up, yawed) == pytest.approx(0.0, abs=1e-7)
    assert tilt_angle(up, tipped) == pytest.approx(np.pi / 2)
    assert tilt_angle(up, start @ ypr_to_matrix(np.array([0.0, 0.3, 0.0]))) == pytest.approx(0.3)
