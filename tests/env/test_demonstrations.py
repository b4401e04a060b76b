"""The scripted demonstrations (docs/task.md section 7): the actions, then lifts of the proxies."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from icub_grasp_env.demonstrations import DemonstrationPolicy
from icub_grasp_env.envs import ICubGraspEnv
from icub_grasp_env.envs.action import ActionMapping
from icub_grasp_env.robot.spec_tables import HAND_MOTORS

TOP = np.array([m.upper for m in HAND_MOTORS])


class _FakeTask:
    """The env facts the policy reads, without physics: a grasp 5 cm along -y."""

    def __init__(self):
        self.action_mapping = ActionMapping(HAND_MOTORS, np.zeros(9), TOP)
        self.cartesian_target = np.array([-0.3, 0.2, 1.0, 0.0, 0.0, 0.0])
        self.grasp_pose = SimpleNamespace(position=np.array([-0.3, 0.15, 1.0]))
        self.planner = SimpleNamespace()  # one that sets no demo_close_lead
        self.unwrapped = self


def test_policy_phases_approach_close_lift():
    task = _FakeTask()
    policy = DemonstrationPolicy(approach_steps=50, close_steps=500, approach_past=0.02)
    policy.reset(task)
    motors = np.full(9, 0.01)
    motors[1] = 1.5708  # thumb opposed
    mapping = task.action_mapping
    moved, targets = np.zeros(3), []
    for step in range(600):
        action = policy.act({"joints": motors})
        assert action.shape == (15,) and action.dtype == np.float32
        assert np.all(np.abs(action) <= 1.0)
        scaled = mapping.scale(action)
        if step < 50:
            moved += scaled[:3]
            np.testing.assert_allclose(scaled[6:], 0.0, atol=1e-7)  # fingers hold
        elif step < 550:
            np.testing.assert_allclose(scaled[:6], 0.0, atol=1e-12)
        else:
            np.testing.assert_allclose(scaled[:3], [0, 0, 0.002], atol=1e-12)  # lift 2 mm a step
        motors = mapping.finger_targets(scaled, motors)  # a hand that reaches its targets
        task.cartesian_target = task.cartesian_target + scaled[:6]  # an arm that follows
        targets.append(motors.copy())
    np.testing.assert_allclose(moved, [0.0, -0.07, 0.0], atol=1e-9)  # the grasp line, 2 cm past
    targets = np.array(targets)
    assert np.all(np.diff(targets[50:550, 2:], axis=0) >= -1e-12)  # ramps only close
    np.testing.assert_allclose(targets[549, 2:], TOP[2:], atol=1e-9)  # closed after 500 steps
    np.testing.assert_allclose(targets[300, 2:], 0.01 + (TOP[2:] - 0.01) * 251 / 500, atol=1e-9)
    np.testing.assert_allclose(targets[:, 1], 1.5708)  # thumb opposition held
    np.testing.assert_allclose(targets[:, 0], 0.01)  # abduction held


def test_the_planner_sets_the_squeeze_unless_the_policy_is_given_one():
    def blocked_fingers_step(policy: DemonstrationPolicy, task: _FakeTask) -> np.ndarray:
        """The finger deltas 20 steps into the closing, the fingers blocked where they began."""
        policy.reset(task)
        for _ in range(70):
            action = policy.act({"joints": np.full(9, 0.01)})
        return task.action_mapping.scale(action)[8:]

    plain, firm = _FakeTask(), _FakeTask()
    firm.planner.demo_close_lead = 10.0  # as VGNPlanner sets it
    span = TOP[2:] - 0.01
    lead = {  # each flexion target leads its blocked finger by span * lead / close_steps
        name: blocked_fingers_step(DemonstrationPolicy(close_steps=500, **kw), task)
        for name, task, kw in [
            ("plain", plain, {}),
            ("firm", firm, {}),
            ("given", firm, {"close_lead": 3.0}),
        ]
    }
    np.testing.assert_allclose(lead["plain"], span * 3.0 / 500, rtol=1e-6)
    np.testing.assert_allclose(lead["firm"], span * 10.0 / 500, rtol=1e-6)
    np.testing.assert_allclose(lead["given"], lead["plain"], rtol=1e-6)


def test_a_perturbed_step_is_undone_by_the_next():
    task = _FakeTask()
    policy = DemonstrationPolicy(approach_steps=50, close_steps=40)
    policy.reset(task)
    motors = np.full(9, 0.01)
    mapping = task.action_mapping
    for step in range(60):
        scaled = mapping.scale(policy.act({"joints": motors}))
        if step == 10:  # the arm and the hand are pushed off the schedule
            scaled[0] += 0.001
            scaled[6:] += 0.1
        if step == 11:
            np.testing.assert_allclose(scaled[0], -0.001, atol=1e-12)  # the push taken back
            np.testing.assert_allclose(scaled[1], -0.07 / 50)  # and the approach goes on
            np.testing.assert_allclose(scaled[6:], -0.1, atol=1e-12)  # the motors opened again
        motors = mapping.finger_targets(scaled, motors)
        task.cartesian_target = task.cartesian_target + scaled[:6]


@pytest.mark.parametrize("obj", ["mustard_bottle"])
def test_demonstrations_with_noise_injected_still_lift(obj):
    env = ICubGraspEnv(obj=obj, max_episode_steps=400)
    policy, rng, lifted = DemonstrationPolicy(close_steps=40), np.random.default_rng(0), 0
    for seed in range(3):
        obs, _ = env.reset(seed=seed)
        policy.reset(env)
        while True:
            action = np.clip(policy.act(obs) + 0.3 * rng.standard_normal(15), -1, 1)
            obs, _, terminated, truncated, info = env.step(action)
            if terminated or truncated:
                break
        lifted += info["is_success"]
    env.close()
    assert lifted >= 2


EPISODES = 30
RANDOM_EPISODES = 5  # random actions run the full 1000 steps: fewer episodes keep the test short


def _successes(env: ICubGraspEnv, policy, episodes: int) -> int:
    """Episodes of seeds 0..episodes-1 that end in success."""
    count = 0
    for seed in range(episodes):
        obs, _ = env.reset(seed=seed)
        if policy is not None:
            policy.reset(env)
        rng = np.random.default_rng(seed)
        for _ in range(1000):  # approach 50 + close 500 + lift: success comes before 700
            action = rng.uniform(-1, 1, 15) if policy is None else policy.act(obs)
            obs, _, terminated, truncated, info = env.step(action)
            if terminated or truncated:
                break
        count += info["is_success"]
    return count


@pytest.mark.slow
@pytest.mark.parametrize("obj", ["sugar_box", "tomato_soup_can", "mustard_bottle"])
def test_demonstrations_lift_the_proxies(obj):
    env = ICubGraspEnv(obj=obj)
    scripted = _successes(env, DemonstrationPolicy(), EPISODES)
    random = _successes(env, None, RANDOM_EPISODES)
    print(f"{obj}: scripted {scripted}/{EPISODES} lifted, random {random}/{RANDOM_EPISODES}")
    env.close()
    assert random == 0
    assert scripted >= EPISODES // 2
