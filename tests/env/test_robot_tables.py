"""spec_tables holds exactly the numbers of docs/task.md section 1 (written out here anew)."""

from __future__ import annotations

import pytest
from icub_grasp_env.robot import spec_tables as st

EXPECTED_OFFSETS = {
    "thumb": (0.0211, 0.026, 0.022),
    "index": (0.0148, 0.0259, 0.022),
    "middle": (0.0153, 0.0258, 0.024),
    "ring": (0.0148, 0.0259, 0.022),
    "little": (0.0148, 0.0219, 0.019),
}
EXPECTED_FIRST_JOINT_RANGE = {
    "thumb": (0.0, 1.5708),
    "index": (0.0, 0.349),
    "middle": (0.0, 0.0),
    "ring": (-0.349, 0.0),
    "little": (-0.349, 0.0),
}
EXPECTED_MOTORS = {
    "r_hand_finger": (1.047, {"index_0": 1, "ring_0": -1, "little_0": -1}),
    "r_thumb_oppose": (1.5708, {"thumb_0": 1}),
    "r_thumb_proximal": (1.5708, {"thumb_1": 1}),
    "r_thumb_distal": (2.966, {"thumb_2": 1, "thumb_3": 1}),
    "r_index_proximal": (1.5708, {"index_1": 1}),
    "r_index_distal": (2.966, {"index_2": 1, "index_3": 1}),
    "r_middle_proximal": (1.5708, {"middle_1": 1}),
    "r_middle_distal": (2.966, {"middle_2": 1, "middle_3": 1}),
    "r_pinky": (4.36, {f"{f}_{i}": 0.5 for f in ("ring", "little") for i in (1, 2, 3)}),
}


def test_fingertip_order_and_offset():
    assert st.FINGERTIPS == ("thumb", "index", "middle", "ring", "little")
    assert st.FINGERTIP_OFFSET == 0.0168
    assert (st.FINGERTIP_FRICTION, st.FINGERTIP_CONDIM, st.PHALANX_FRICTION) == (3.5, 4, 1.0)


@pytest.mark.parametrize("finger", list(EXPECTED_OFFSETS))
def test_hand_joints_match_spec(finger):
    joints = [j for j in st.HAND_JOINTS if j.finger == finger]
    assert [j.name for j in joints] == [f"{finger}_{i}" for i in range(4)]
    assert tuple(j.offset for j in joints) == (*EXPECTED_OFFSETS[finger], 0.0168)
    assert (joints[0].lower, joints[0].upper) == EXPECTED_FIRST_JOINT_RANGE[finger]
    assert all((j.lower, j.upper) == (0.0, 1.5708) for j in joints[1:])
    assert joints[0].locked == (finger == "middle")


def test_hand_motors_match_spec():
    assert [m.name for m in st.HAND_MOTORS] == list(EXPECTED_MOTORS)
    for motor in st.HAND_MOTORS:
        upper, coupling = EXPECTED_MOTORS[motor.name]
        assert (motor.lower, motor.upper) == (0.0, upper)
        assert dict(motor.coupling) == coupling
        assert 20.0 <= motor.kp <= 25.0


def test_initial_posture_follows_spec_and_limits():
    motors = st.INITIAL_HAND_MOTORS
    assert motors["r_thumb_oppose"] == 1.5708 and motors["r_pinky"] == 0.3
    others = set(motors) - {"r_thumb_oppose", "r_pinky"}
    assert all(motors[m] == 0.01 for m in others)
    joints = {j.name: j for j in st.HAND_JOINTS}
    for name, joint in joints.items():
        assert joint.lower <= st.INITIAL_POSTURE[name] <= joint.upper, name
    assert st.INITIAL_POSTURE["ring_1"] == pytest.approx(0.1)  # 0.3 = 0.5 * 6 * 0.1
    assert set(st.INITIAL_POSTURE) == set(joints) | set(st.ARM_JOINTS) | set(st.NECK_JOINTS)


def test_arm_joints_are_torso_then_right_arm():
    assert st.ARM_JOINTS[:3] == ("torso_pitch", "torso_roll", "torso_yaw")
    assert len(st.ARM_JOINTS) == 10 and all(j.startswith("r_") for j in st.ARM_JOINTS[3:])
    assert all(100.0 <= st.BODY_JOINT_KP[j] <= 990.0 for j in st.ARM_JOINTS + st.NECK_JOINTS)


def test_object_area_lies_on_the_table_in_front_of_the_robot():
    (x0, x1), (y0, y1) = st.OBJECT_AREA["x"], st.OBJECT_AREA["y"]
    assert x1 - x0 == pytest.approx(0.10) and y1 - y0 == pytest.approx(0.20)
    tx, ty, _ = st.TABLE_POS
    hx, hy, _ = st.TABLE_HALF_SIZE
    assert tx - hx < x0 < x1 < tx + hx and ty - hy < y0 < y1 < ty + hy
    assert st.TABLE_POS[2] + st.TABLE_HALF_SIZE[2] == pytest.approx(st.TABLE_TOP_Z)
