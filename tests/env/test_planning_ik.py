"""Damped least-squares IK on a 7-DoF test arm: accuracy, joint limits, failure report, Jacobian."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from icub_grasp_env.planning import IKSolver, chain_model, solve_ik
from icub_grasp_env.planning.rotations import rotation_error
from scipy.spatial.transform import Rotation

# A free-floating box first, so that the arm's qpos/dof addresses differ from its joint ids.
ARM = """
<mujoco>
  <compiler angle="radian"/>
  <worldbody>
    <body name="box" pos="1 1 0.1"><freejoint/><geom type="box" size="0.05 0.05 0.05"/></body>
    <body name="base" pos="0 0 0.5">
      <joint name="j1" axis="0 0 1" range="-2.8 2.8"/>
      <geom type="capsule" fromto="0 0 0 0 0 0.1" size="0.03"/>
      <body pos="0 0 0.1">
        <joint name="j2" axis="0 1 0" range="-1.7 1.7"/>
        <geom type="capsule" fromto="0 0 0 0 0 0.3" size="0.03"/>
        <body pos="0 0 0.3">
          <joint name="j3" axis="0 0 1" range="-2.8 2.8"/><geom size="0.03"/>
          <body>
            <joint name="j4" axis="0 1 0" range="-2.9 -0.1"/>
            <geom type="capsule" fromto="0 0 0 0 0 0.3" size="0.03"/>
            <body pos="0 0 0.3">
              <joint name="j5" axis="0 0 1" range="-2.8 2.8"/><geom size="0.03"/>
              <body>
                <joint name="j6" axis="0 1 0" range="-0.5 3.7"/>
                <geom type="capsule" fromto="0 0 0 0 0 0.1" size="0.03"/>
                <body pos="0 0 0.1">
                  <joint name="j7" axis="0 0 1" range="-2.8 2.8"/><geom size="0.03"/>
                  <site name="tool" pos="0 0 0.05"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
"""
JOINTS = [f"j{i}" for i in range(1, 8)]
HOME = np.array([0.0, 0.3, 0.0, -1.5, 0.0, 1.5, 0.0])


@pytest.fixture(scope="module")
def arm():
    """The test arm's model and an IK solver for its tool site."""
    model = mujoco.MjModel.from_xml_string(ARM)
    return model, IKSolver(model, "tool", JOINTS)


def _site_pose(model, solver, q) -> tuple[np.ndarray, np.ndarray]:
    """Forward kinematics of the tool site at joint values q, on a fresh MjData."""
    data = mujoco.MjData(model)
    data.qpos[solver.qpos_adr] = q
    mujoco.mj_kinematics(model, data)
    return data.site_xpos[solver.site_id].copy(), data.site_xmat[solver.site_id].reshape(
        3, 3
    ).copy()


def test_reaches_reachable_targets_within_a_millimetre_and_a_degree(arm) -> None:
    model, solver = arm
    rng = np.random.default_rng(0)
    data = mujoco.MjData(model)
    for _ in range(20):
        q_true = rng.uniform(solver.lower, solver.upper)
        pos, rot = _site_pose(model, solver, q_true)
        q_start = np.clip(q_true + rng.normal(scale=0.3, size=7), solver.lower, solver.upper)
        result = solver.solve(data, pos, rot, q_start, max_iters=100)
        assert result.converged
        assert np.all(result.qpos >= solver.lower) and np.all(result.qpos <= solver.upper)
        reached_pos, reached_rot = _site_pose(model, solver, result.qpos)
        assert np.linalg.norm(reached_pos - pos) < 0.001
        assert np.degrees(np.linalg.norm(rotation_error(rot, reached_rot))) < 1.0
        assert result.pos_error == pytest.approx(np.linalg.norm(reached_pos - pos), abs=1e-12)


def test_tracks_a_moving_target_in_few_iterations_when_warm_started(arm) -> None:
    model, solver = arm
    data = mujoco.MjData(model)
    pos, rot = _site_pose(model, solver, HOME)
    q, iterations = HOME.copy(), []
    for step in range(100):  # 2 mm and 0.01 rad per step, the largest action
        pos = pos + np.array([0.002, 0.0, -0.001])
        rot = Rotation.from_rotvec([0.0, 0.0, 0.01]).as_matrix() @ rot
        result = solver.solve(data, pos, rot, q)
        assert result.converged, step
        q, iterations = result.qpos, [*iterations, result.iterations]
    assert max(iterations) <= 3


def _track_cases(solver, rng):
    """(q, target position, target quaternion) from q within limits, some joints on a limit."""
    model = solver.model
    for case in range(30):
        q = rng.uniform(solver.lower, solver.upper)
        if case % 3 == 0:  # joints on their limits: the step that leaves them frozen is redone
            q[[1, 3]] = solver.lower[[1, 3]]
            q[5] = solver.upper[5]
        pos, rot = _site_pose(model, solver, q + rng.normal(scale=0.05, size=7))
        if case % 10 == 1:  # already on target: no step
            pos, rot = _site_pose(model, solver, q)
        yield q, pos, Rotation.from_matrix(rot).as_quat(scalar_first=True)


def test_track_is_one_solve_iteration_bit_for_bit(arm) -> None:
    model, solver = arm
    solve_data, track_data = mujoco.MjData(model), mujoco.MjData(model)
    steps = 0
    for q, pos, quat in _track_cases(solver, np.random.default_rng(3)):
        quat = quat * 2.0  # track normalises the target as solve does
        expected = solver.solve(solve_data, pos, quat, q, max_iters=1)
        tracked = q.copy()
        error = solver.track(track_data, pos, quat, tracked)
        np.testing.assert_array_equal(tracked, expected.qpos)
        assert error == expected.pos_error
        steps += expected.iterations
    np.testing.assert_array_equal(track_data.qpos, mujoco.MjData(model).qpos)  # only read
    assert 20 <= steps < 30  # most cases step, the ones on target do not


# A chain with what the test arm lacks: a slide, joint anchors off the body origin, qpos0 != 0
# (a ref), a rotated site, and a hinge on the chain that IK does not move.
ODD_CHAIN = """
<mujoco>
  <compiler angle="radian"/>
  <worldbody>
    <body pos="0.1 0 0.4" quat="0.9 0.1 0.3 0.2">
      <joint name="fixed" axis="1 0 0" range="-1 1"/><geom size="0.02"/>
      <body pos="0 0.05 0.1">
        <joint name="lift" type="slide" axis="0 0.6 0.8" range="-0.2 0.2" ref="0.05"/>
        <geom size="0.02"/>
        <body pos="0 0 0.2" quat="0.7 0 0.7 0">
          <joint name="elbow" axis="0 1 0" pos="0.03 0 -0.02" range="-2 2" ref="0.4"/>
          <joint name="twist" axis="0 0 1" pos="0 0.01 0" range="-2 2"/><geom size="0.02"/>
          <body pos="0.25 0 0">
            <joint name="wrist" axis="1 1 0" pos="-0.02 0 0.01" range="-2 2"/><geom size="0.02"/>
            <site name="tip" pos="0.05 0.02 0" quat="0.8 0.6 0 0"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
"""
ODD_JOINTS = ["lift", "elbow", "twist", "wrist"]


def test_errors_are_those_of_mujocos_kinematics_on_any_chain() -> None:
    model = mujoco.MjModel.from_xml_string(ODD_CHAIN)
    solver = IKSolver(model, "tip", ODD_JOINTS)
    data, reference, rng = mujoco.MjData(model), mujoco.MjData(model), np.random.default_rng(7)
    target_pos, target_rot = np.array([0.3, 0.1, 0.5]), Rotation.from_rotvec([0.3, -0.2, 1.0])
    for _ in range(20):
        fixed, q = rng.uniform(-1, 1), rng.uniform(solver.lower, solver.upper)
        data.qpos[0] = reference.qpos[0] = fixed  # read from the data: IK does not move it
        reference.qpos[solver.qpos_adr] = q
        mujoco.mj_kinematics(model, reference)
        result = solver.solve(data, target_pos, target_rot.as_matrix(), q, max_iters=0)
        site_rot = reference.site_xmat[0].reshape(3, 3)
        assert result.pos_error == pytest.approx(
            np.linalg.norm(target_pos - reference.site_xpos[0]), abs=1e-12
        )
        assert result.rot_error == pytest.approx(
            np.linalg.norm(rotation_error(target_rot.as_matrix(), site_rot)), abs=1e-9
        )


def test_solves_on_a_chain_with_slides_offsets_and_a_fixed_joint() -> None:
    model = mujoco.MjModel.from_xml_string(ODD_CHAIN)
    solver = IKSolver(model, "tip", ODD_JOINTS)
    rng = np.random.default_rng(8)
    for _ in range(10):
        data = mujoco.MjData(model)
        data.qpos[0] = rng.uniform(-1, 1)
        q_true = rng.uniform(solver.lower, solver.upper) * 0.8
        data.qpos[solver.qpos_adr] = q_true
        mujoco.mj_kinematics(model, data)
        pos, rot = data.site_xpos[0].copy(), data.site_xmat[0].reshape(3, 3).copy()
        start = np.clip(q_true + rng.normal(scale=0.1, size=4), solver.lower, solver.upper)
        result = solver.solve(data, pos, rot, start, max_iters=100)
        assert result.converged and result.iterations < 20
        np.testing.assert_allclose(data.site_xpos[0], pos, atol=2e-4)  # left at the solution


def test_the_chain_model_puts_the_site_where_the_full_model_does(arm) -> None:
    model, solver = arm
    chain = chain_model(model, "tool")
    assert (chain.nbody, chain.njnt, chain.ngeom, chain.nsite) == (8, 7, 0, 1)  # world + 7
    assert [chain.joint(i).name for i in range(chain.njnt)] == JOINTS
    np.testing.assert_array_equal(chain.jnt_range, model.jnt_range[solver.joint_ids])
    data, rng = mujoco.MjData(chain), np.random.default_rng(5)
    for _ in range(20):
        q = rng.uniform(solver.lower, solver.upper)
        data.qpos[:] = q
        mujoco.mj_kinematics(chain, data)
        pos, rot = _site_pose(model, solver, q)
        np.testing.assert_allclose(data.site_xpos[0], pos, rtol=0, atol=1e-12)
        np.testing.assert_allclose(data.site_xmat[0].reshape(3, 3), rot, rtol=0, atol=1e-12)


def test_a_chain_through_a_free_joint_is_refused() -> None:
    floating = mujoco.MjModel.from_xml_string(
        '<mujoco><worldbody><body><freejoint name="float"/><geom size="0.1"/>'
        '<site name="tip"/></body></worldbody></mujoco>'
    )
    with pytest.raises(ValueError, match=r"hinge and slide joints; not these: \['float'\]"):
        chain_model(floating, "tip")


def test_ik_on_the_chain_model_takes_the_full_models_steps(arm) -> None:
    model, solver = arm
    chain = chain_model(model, "tool")
    on_chain = IKSolver(chain, "tool", JOINTS)  # all of its joints: nothing gathered
    full_data, chain_data = mujoco.MjData(model), mujoco.MjData(chain)
    for q, pos, quat in _track_cases(solver, np.random.default_rng(6)):
        expected, tracked = q.copy(), q.copy()
        error = on_chain.track(chain_data, pos, quat, tracked)
        assert error == pytest.approx(solver.track(full_data, pos, quat, expected), abs=1e-12)
        np.testing.assert_allclose(tracked, expected, rtol=0, atol=1e-9)
        result = on_chain.solve(chain_data, pos, quat, q, max_iters=100)
        np.testing.assert_allclose(
            result.qpos, solver.solve(full_data, pos, quat, q, max_iters=100).qpos, atol=1e-6
        )


def test_joint_limits_hold_when_the_target_needs_more(arm) -> None:
    model = arm[0]
    narrow = mujoco.MjModel.from_xml_string(ARM.replace('range="-1.7 1.7"', 'range="0.2 0.4"'))
    solver = IKSolver(narrow, "tool", JOINTS)
    q_true = HOME.copy()
    q_true[1] = -1.0  # outside j2's narrowed range
    pos, rot = _site_pose(model, solver, q_true)
    result = solver.solve(mujoco.MjData(narrow), pos, rot, HOME, max_iters=200)
    assert 0.2 <= result.qpos[1] <= 0.4
    assert np.all(result.qpos >= solver.lower) and np.all(result.qpos <= solver.upper)


def test_an_unreachable_target_is_reported(arm) -> None:
    model, solver = arm
    result = solver.solve(mujoco.MjData(model), [2.0, 0.0, 0.5], np.eye(3), HOME, max_iters=100)
    assert not result.converged
    assert result.pos_error > 0.03
    assert result.iterations == 100


def test_only_the_scratch_data_and_only_the_ik_joints_change(arm) -> None:
    model, solver = arm
    data = mujoco.MjData(model)
    data.qpos[:7] = [1.0, 1.0, 0.1, 1.0, 0.0, 0.0, 0.0]  # the free box
    before = data.qpos.copy()
    pos, rot = _site_pose(model, solver, HOME + 0.1)
    result = solver.solve(data, pos, rot, HOME)
    np.testing.assert_array_equal(data.qpos[:7], before[:7])
    np.testing.assert_array_equal(data.qpos[solver.qpos_adr], result.qpos)


def test_quaternion_and_matrix_targets_agree(arm) -> None:
    model, solver = arm
    pos, rot = _site_pose(model, solver, HOME + 0.2)
    quat = Rotation.from_matrix(rot).as_quat(scalar_first=True)
    a = solve_ik(model, mujoco.MjData(model), "tool", JOINTS, pos, rot, HOME)
    b = solve_ik(model, mujoco.MjData(model), solver.site_id, solver.joint_ids, pos, quat, HOME)
    np.testing.assert_allclose(a.qpos, b.qpos, atol=1e-9)


def test_posture_pull_keeps_the_task_and_moves_towards_the_posture(arm) -> None:
    model, solver = arm
    pos, rot = _site_pose(model, solver, HOME + 0.3)
    posture = HOME + np.array([0.0, 0.0, 0.6, 0.0, -0.6, 0.0, 0.0])
    plain = solver.solve(mujoco.MjData(model), pos, rot, HOME, max_iters=200)
    pulled = solver.solve(
        mujoco.MjData(model), pos, rot, HOME, max_iters=200, posture=posture, posture_gain=0.2
    )
    assert plain.converged and pulled.converged
    assert np.linalg.norm(pulled.qpos - posture) < np.linalg.norm(plain.qpos - posture)


def test_jacobian_columns_match_finite_differences(arm) -> None:
    model, solver = arm
    q = HOME + 0.1
    data = mujoco.MjData(model)
    data.qpos[solver.qpos_adr] = q
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    jacp, jacr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
    mujoco.mj_jacSite(model, data, jacp, jacr, solver.site_id)
    pos0, rot0 = _site_pose(model, solver, q)
    for k in range(7):
        dq = np.zeros(7)
        dq[k] = 1e-6
        pos1, rot1 = _site_pose(model, solver, q + dq)
        np.testing.assert_allclose(jacp[:, solver.dof_adr[k]], (pos1 - pos0) / 1e-6, atol=1e-5)
        np.testing.assert_allclose(
            jacr[:, solver.dof_adr[k]], rotation_error(rot1, rot0) / 1e-6, atol=1e-5
        )


@pytest.mark.parametrize("angle", [1e-7, 0.5, 2.0, np.pi - 1e-4, np.pi])
def test_rotation_error_is_the_rotation_vector(angle: float) -> None:
    axis = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    base = Rotation.from_rotvec([0.2, 0.1, -0.4]).as_matrix()
    target = Rotation.from_rotvec(angle * axis).as_matrix() @ base
    err = rotation_error(target, base)
    assert np.linalg.norm(err) == pytest.approx(angle, abs=1e-9)
    np.testing.assert_allclose(Rotation.from_rotvec(err).as_matrix() @ base, target, atol=1e-6)


def test_bad_inputs_are_rejected(arm) -> None:
    model, solver = arm
    with pytest.raises(ValueError, match="hinge or slide joints only"):
        IKSolver(model, "tool", [0])  # the free joint
    with pytest.raises(ValueError, match="joint_ids is empty"):
        IKSolver(model, "tool", [])
    with pytest.raises(ValueError, match="target_rot must be"):
        solver.solve(mujoco.MjData(model), np.zeros(3), np.eye(2))
    with pytest.raises(ValueError, match="posture must have 7 values"):
        solver.solve(
            mujoco.MjData(model), np.zeros(3), np.eye(3), posture=np.zeros(2), posture_gain=1.0
        )
    with pytest.raises(ValueError, match="q_init must have 7 values"):
        solver.solve(mujoco.MjData(model), np.zeros(3), np.eye(3), np.zeros(3))
