"""ICubGrasp-v0 as a Gymnasium env: registration, the env checker, spaces, seeding, vector envs."""

from __future__ import annotations

import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from icub_grasp_env.envs import ICubGraspEnv, SuperquadricPlanner
from icub_grasp_env.envs.pose import ypr_to_matrix
from icub_grasp_env.errors import InvalidActionError, PlanningError
from icub_grasp_env.objects import object_sets

OBJ = "tomato_soup_can"
USER_SCRIPT = f"""
import gymnasium as gym
env = gym.make("icub_grasp_env:ICubGrasp-v0", obj="{OBJ}")
assert type(env.unwrapped).__name__ == "ICubGraspEnv" and env.spec.max_episode_steps == 2000
import icub_grasp_env
env = gym.make("ICubGrasp-v0", obj="{OBJ}")
print(env.unwrapped.frame_skip)
"""


@pytest.fixture(scope="module")
def env():
    """One state-mode env (privileged, rgb_array) shared by the module's tests."""
    env = gym.make("ICubGrasp-v0", obj=OBJ, privileged=True, render_mode="rgb_array")
    yield env
    env.close()


def _rollout(env: gym.Env, seed: int, steps: int) -> tuple[list[dict], list[float]]:
    obs, _ = env.reset(seed=seed)
    actions = np.random.default_rng(seed).uniform(-1, 1, size=(steps, 15)).astype(np.float32)
    observations, rewards = [obs], []
    for action in actions:
        obs, reward, terminated, truncated, _ = env.step(action)
        observations.append(obs)
        rewards.append(reward)
        if terminated or truncated:
            break
    return observations, rewards


def test_both_import_forms_make_the_env(tmp_path):
    result = subprocess.run(
        [sys.executable, "-c", USER_SCRIPT],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip().splitlines()[-1] == "5"


def test_env_exposes_model_data_frame_skip(env):
    task = env.unwrapped
    assert task.frame_skip == 5
    assert task.model.opt.timestep == pytest.approx(0.005)
    assert task.data.qpos.shape == (task.model.nq,)


def test_check_env_state_mode(env):
    check_env(env.unwrapped, skip_render_check=True)  # "human" needs a display: see test_render


def test_check_env_pixel_mode():
    env = ICubGraspEnv(obj=OBJ, obs_mode="pixels", image_size=(48, 64))
    check_env(env, skip_render_check=True)
    obs, _ = env.reset(seed=1)
    assert obs["pixels"].shape == (3, 48, 64, 3) and obs["pixels"].dtype == np.uint8
    np.testing.assert_array_equal(obs["pixels"][0], obs["pixels"][2])  # reset: three copies
    first = obs["pixels"][0].copy()
    obs, *_ = env.step(np.zeros(15, dtype=np.float32))
    np.testing.assert_array_equal(obs["pixels"][1], first)  # history shifts, newest first
    assert obs["pixels"][0].std() > 0  # a real picture, not a blank buffer
    env.close()


def test_observation_shapes_and_privileged_pose(env):
    obs, info = env.reset(seed=3)
    assert {k: v.shape for k, v in obs.items()} == {
        "cartesian": (6,),
        "joints": (9,),
        "touch": (5,),
        "superquadric_center": (3,),
        "object_pose": (7,),
    }
    task = env.unwrapped
    np.testing.assert_array_equal(obs["object_pose"], task.data.qpos[task.scene.ids.object_qpos])
    np.testing.assert_allclose(obs["cartesian"][:3], task.data.site_xpos[task.scene.ids.hand_site])
    # the hand starts 5 cm before the planned grasp, the estimate near the true object
    assert np.linalg.norm(obs["cartesian"][:3] - task.grasp_pose.position) == pytest.approx(
        0.05, abs=0.01
    )
    assert np.linalg.norm(obs["superquadric_center"] - obs["object_pose"][:3]) < 0.05
    assert info == {"is_success": False, "termination": None, "object": OBJ}


def test_hand_frame_keys_hold_the_centre_in_the_hand_frame_and_the_hand_rotation():
    env = gym.make("ICubGrasp-v0", obj=OBJ, hand_frame=True)
    obs, _ = env.reset(seed=3)
    for _ in range(5):
        obs, *_ = env.step(env.action_space.sample())
    assert env.observation_space.contains(obs)
    rotation = ypr_to_matrix(obs["cartesian"][3:])  # the same pose as cartesian says
    np.testing.assert_allclose(obs["hand_rotation"], rotation.reshape(9), atol=1e-9)
    expected = rotation.T @ (obs["superquadric_center"] - obs["cartesian"][:3])
    np.testing.assert_allclose(obs["center_in_hand"], expected, atol=1e-9)
    # 5 cm before the planned grasp, the centre lies ahead of the palm (hand z) near the axis
    assert 0.05 < obs["center_in_hand"][2] < 0.2
    env.close()


def test_elapsed_counts_the_steps_since_the_reset_in_hundreds():
    env = gym.make("ICubGrasp-v0", obj=OBJ, elapsed=True)
    obs, _ = env.reset(seed=3)
    seen = [obs["elapsed"][0]]
    for _ in range(3):
        obs, *_ = env.step(np.zeros(env.action_space.shape, dtype=np.float32))
        seen.append(obs["elapsed"][0])
    assert env.observation_space.contains(obs)
    assert seen == [0.0, 0.01, 0.02, 0.03]
    obs, _ = env.reset(seed=4)
    assert obs["elapsed"][0] == 0.0  # a new episode's clock starts again
    env.close()


def test_same_seed_same_episode_bit_for_bit(env):
    other = gym.make("ICubGrasp-v0", obj=OBJ, privileged=True)
    first_obs, first_rewards = _rollout(env, seed=7, steps=40)
    second_obs, second_rewards = _rollout(other, seed=7, steps=40)
    assert first_rewards == second_rewards
    for a, b in zip(first_obs, second_obs, strict=True):
        for key in a:
            np.testing.assert_array_equal(a[key], b[key])
    third_obs, _ = _rollout(other, seed=8, steps=1)
    assert not np.array_equal(third_obs[0]["object_pose"], first_obs[0]["object_pose"])
    other.close()


BAD_ACTIONS = {
    "nan finger": (np.r_[np.zeros(6), 0.5, np.nan, np.zeros(7)], "entry 7 (r_thumb_oppose) is nan"),
    "inf cartesian": (np.r_[np.zeros(2), np.inf, np.zeros(12)], "action entry 2 (z) is inf"),
    "shape (14,)": (np.zeros(14, np.float32), "action of shape (14,): expected shape (15,)"),
    "shape (1, 15)": (np.zeros((1, 15), np.float32), "of shape (1, 15): expected shape (15,)"),
}


@pytest.mark.parametrize("case", list(BAD_ACTIONS))
def test_a_bad_action_is_refused_and_leaves_the_sim_untouched(env, case):
    bad, message = BAD_ACTIONS[case]
    good = np.random.default_rng(4).uniform(-1, 1, size=(2, 15)).astype(np.float32)
    task = env.unwrapped
    env.reset(seed=4)
    env.step(good[0])
    data = task.data
    before = (data.qpos.copy(), data.qvel.copy(), data.ctrl.copy(), data.time)
    with pytest.raises(InvalidActionError) as error:
        env.step(bad)
    assert isinstance(error.value, ValueError) and message in str(error.value)
    assert "\n" not in str(error.value)
    np.testing.assert_array_equal(data.qpos, before[0])
    np.testing.assert_array_equal(data.qvel, before[1])
    np.testing.assert_array_equal(data.ctrl, before[2])
    assert data.time == before[3]
    # the episode goes on as if the bad action had never been sent
    obs = env.step(good[1])[0]
    env.reset(seed=4)
    env.step(good[0])
    expected = env.step(good[1])[0]
    for key in expected:
        np.testing.assert_array_equal(obs[key], expected[key])


def test_render_rgb_array(env):
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (480, 640, 3) and frame.dtype == np.uint8 and frame.std() > 0


def test_object_list_draws_one_per_episode():
    env = ICubGraspEnv(obj=["tomato_soup_can", "sugar_box"])
    seen = {env.reset(seed=seed)[1]["object"] for seed in range(6)}
    assert seen == {"tomato_soup_can", "sugar_box"}
    assert len(env._scenes) == 2  # each scene compiled once, then reused
    env.close()


def test_named_set_draws_from_the_set():
    env = ICubGraspEnv(obj="ycb_video")
    _, info = env.reset(seed=5)
    assert info["object"] in object_sets()["ycb_video"]
    assert env.object_names == object_sets()["ycb_video"]
    env.close()


def _make() -> gym.Env:
    return gym.make("ICubGrasp-v0", obj=OBJ)


@pytest.mark.parametrize(
    ("vector_cls", "options"),
    [(gym.vector.SyncVectorEnv, {}), (gym.vector.AsyncVectorEnv, {"context": "spawn"})],
)
def test_vector_envs(vector_cls, options):
    envs = vector_cls([_make] * 2, **options)
    obs, info = envs.reset(seed=[1, 2])
    assert obs["cartesian"].shape == (2, 6)
    assert not np.array_equal(obs["superquadric_center"][0], obs["superquadric_center"][1])
    obs, reward, _, _, info = envs.step(np.zeros((2, 15), dtype=np.float32))
    assert reward.shape == (2,) and list(info["object"]) == [OBJ, OBJ]
    envs.close()


class _CountingPlanner:
    """A plug-in planner: delegates to the superquadric one, or finds nothing."""

    def __init__(self, finds: bool):
        self.finds, self.calls = finds, 0
        self._inner = SuperquadricPlanner()

    def plan(self, points, table_height, rng):
        self.calls += 1
        return self._inner.plan(points, table_height, rng) if self.finds else None


def test_plugged_in_planner_is_used():
    planner = _CountingPlanner(finds=True)
    env = ICubGraspEnv(obj=OBJ, grasp_planner=planner)
    env.reset(seed=0)
    assert planner.calls >= 1
    env.close()


def test_no_grasp_raises_after_bounded_retries():
    planner = _CountingPlanner(finds=False)
    env = ICubGraspEnv(obj=OBJ, grasp_planner=planner, max_reset_attempts=3)
    with pytest.raises(PlanningError, match=f"no grasp for object '{OBJ}' after 3 placements"):
        env.reset(seed=0)
    assert planner.calls == 3
    env.close()
