"""Each episode end of ICubGrasp-v0 triggered on purpose, its reward (docs/task.md section 5)."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from icub_grasp_env.envs import ICubGraspEnv

ZERO = np.zeros(15, dtype=np.float32)


@pytest.fixture(scope="module")
def env():
    """One env on the soup can proxy, shared by the module's tests (each test resets it)."""
    env = ICubGraspEnv(obj="tomato_soup_can")
    yield env
    env.close()


@pytest.fixture(scope="module")
def tall_env():
    """The mustard bottle proxy: knocked over, its centre drops 6 cm (the topple rule of YCB
    objects is the height drop; the tilt rule is for MSO objects)."""
    env = ICubGraspEnv(obj="mustard_bottle")
    yield env
    env.close()


def _object(env: ICubGraspEnv) -> tuple[np.ndarray, np.ndarray]:
    ids = env.scene.ids
    return env.data.qpos[ids.object_qpos], env.data.qvel[ids.object_qvel]


def test_zero_action_keeps_the_episode_running(env):
    env.reset(seed=0)
    for _ in range(20):
        _, reward, terminated, truncated, info = env.step(ZERO)
        assert not terminated and not truncated
        assert info["termination"] is None and info["is_success"] is False
    assert abs(reward) < 0.5


def test_lifted_object_is_a_success(env):
    env.reset(seed=1)
    qpos, qvel = _object(env)
    qpos[2] += 0.12  # 12 cm up, at rest: still >= 10 cm after one 25 ms step of free fall
    qpos[1] -= 0.3  # and clear of the hand and arm, which it would push as it falls
    qvel[:] = 0.0
    _, reward, terminated, truncated, info = env.step(ZERO)
    assert terminated and not truncated
    assert info["termination"] == "success" and info["is_success"] is True
    assert reward == pytest.approx(1.0, abs=0.05)  # +1 on top of tiny shaping terms (no contact)


def test_toppled_object_is_moved(tall_env):
    env = tall_env
    env.reset(seed=2)
    qpos, qvel = _object(env)
    tipped = np.empty(4)
    mujoco.mju_mulQuat(tipped, [np.cos(np.pi / 4), np.sin(np.pi / 4), 0.0, 0.0], qpos[3:].copy())
    qpos[3:] = tipped  # knocked over onto its side, 90 degrees from upright
    qvel[:] = 0.0
    for _ in range(80):  # it falls onto its side: the centre drops
        _, reward, terminated, _, info = env.step(ZERO)
        if terminated:
            break
    assert terminated and info["termination"] == "object_moved"
    assert reward == -1.0 and info["is_success"] is False


def test_shoved_object_is_moved(tall_env):
    env = tall_env
    env.reset(seed=2)
    _, qvel = _object(env)
    qvel[:] = (0.0, -1.0, 0.0, 25.0, 0.0, 0.0)  # a hard shove with spin: the bottle tips over
    for _ in range(200):
        _, reward, terminated, _, info = env.step(ZERO)
        if terminated:
            break
    assert info["termination"] in ("object_moved", "object_fell")
    assert reward == -1.0


def test_object_below_the_table_top_fell(env):
    env.reset(seed=3)
    qpos, qvel = _object(env)
    qpos[:3] = (-0.5, 1.2, 0.9)  # beside the table (|y| > 1 m), below its top
    qvel[:] = 0.0
    _, reward, terminated, _, info = env.step(ZERO)
    assert terminated and info["termination"] == "object_fell"
    assert reward == -1.0


def test_out_of_reach_target_is_an_ik_failure(env):
    env.reset(seed=4)
    away = ZERO.copy()
    away[1:3] = 1.0  # 2 mm per step up and to the right, off the object, far beyond reach
    steps = 0
    while steps < 1000:
        _, reward, terminated, _, info = env.step(away)
        steps += 1
        if terminated:
            break
    assert info["termination"] == "ik_failure"
    assert info["ik_error"] > 0.03
    assert reward != -1.0  # no failure penalty, only the shaping terms
    assert steps > 10  # the first steps were within reach


def test_with_ik_failure_hold_an_out_of_reach_target_stays_at_the_edge_of_reach():
    env = ICubGraspEnv(obj="tomato_soup_can", ik_failure="hold")
    obs, _ = env.reset(seed=4)
    away = ZERO.copy()
    away[1:3] = 1.0  # as above: the terminate mode ends this by ik_failure
    targets = []
    for _ in range(600):
        obs, _, terminated, truncated, info = env.step(away)
        assert not (terminated or truncated) and info["ik_error"] <= 0.03
        targets.append(env._target[:3].copy())
    # the target moved while reachable, then stopped: the last 100 steps held it still
    assert np.linalg.norm(targets[100] - targets[0]) > 0.1
    np.testing.assert_allclose(targets[-1], targets[-100], atol=0.002)
    np.testing.assert_allclose(obs["cartesian"][:3], targets[-1], atol=0.03)
    env.close()


def test_step_limit_truncates_with_the_timeout_reward():
    env = ICubGraspEnv(obj="tomato_soup_can", max_episode_steps=3)
    env.reset(seed=0)
    results = [env.step(ZERO) for _ in range(3)]
    assert [r[3] for r in results] == [False, False, True]
    assert not any(r[2] for r in results)
    assert results[-1][1] == -1.0 and results[-1][4]["termination"] is None
    env.close()
