"""resprect_agent.TrainedPolicy: a checkpoint acting in the env it was trained in."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from agent_envs import base_checkpoint, train_run  # noqa: F401 (fixture)
from resprect_agent import TrainedPolicy
from resprect_agent.core.checkpoint import load_checkpoint
from resprect_agent.core.evaluate import evaluate
from resprect_agent.core.flatten import ObsFlattener
from resprect_agent.core.networks import Actor
from resprect_agent.errors import CheckpointError, SpaceMismatchError
from resprect_agent.evaluate import evaluate_checkpoint


def test_acts_as_the_checkpoint_actor_in_the_training_env(base_checkpoint) -> None:  # noqa: F811
    policy = TrainedPolicy.load(base_checkpoint)
    assert policy.method == "sac" and policy.config.hidden_sizes == (32, 32)
    env = policy.make_env()
    obs, _ = env.reset(seed=0)
    # the deterministic action, by hand: tanh(mean) of the saved actor on the flat observation
    checkpoint = load_checkpoint(base_checkpoint)
    flat = ObsFlattener(env.observation_space)(obs)
    actor = Actor(flat.size, -torch.ones(1), torch.ones(1), (32, 32))
    actor.load_state_dict(checkpoint.actor)
    mean = actor(torch.as_tensor(flat)[None])[2][0].numpy()
    np.testing.assert_array_equal(policy(obs), mean)
    torch.manual_seed(0)
    drawn = [policy.sample(obs) for _ in range(3)]
    assert all(np.all(np.abs(a) <= 1) for a in drawn) and not np.array_equal(drawn[0], drawn[1])
    # the evaluation CLI runs this same policy
    by_hand = evaluate(env, policy, 2, 10_000)
    assert evaluate_checkpoint(base_checkpoint, None, 2, 10_000).returns == by_hand.returns


def test_a_residual_policy_gets_the_env_that_adds_its_base(tmp_path, base_checkpoint) -> None:  # noqa: F811
    extra = ["--base", str(base_checkpoint), "--set", "hidden_sizes=32,32"]
    assert train_run(tmp_path, "resprect", *extra, steps=50) == 0
    policy = TrainedPolicy.load(tmp_path / "checkpoints" / "last.pt")
    env = policy.make_env(max_episode_steps=5)
    obs, _ = env.reset(seed=1)
    base = TrainedPolicy.load(base_checkpoint)(obs)  # the base sees the obs less its own key
    np.testing.assert_allclose(obs["pretrained_output"], base)
    residual = policy(obs)
    obs, _, _, truncated, info = env.step(residual)
    np.testing.assert_allclose(info["total_action"], np.clip(base + residual, -1, 1), rtol=1e-6)
    for _ in range(4):
        obs, _, _, truncated, _ = env.step(policy(obs))
    assert truncated  # the max_episode_steps asked for


def test_other_object_and_bad_files(tmp_path, base_checkpoint) -> None:  # noqa: F811
    policy = TrainedPolicy.load(base_checkpoint)
    assert policy.make_env(obj="heavy").unwrapped.inner.m == 2.0
    bad = tmp_path / "bad.pt"
    bad.write_bytes(b"not a checkpoint")
    with pytest.raises(CheckpointError, match=f"checkpoint {bad} is corrupt"):
        TrainedPolicy.load(bad)
    with pytest.raises(CheckpointError, match="does not exist"):
        TrainedPolicy.load(tmp_path / "missing.pt")
    wrong = tmp_path / "box"
    assert train_run(wrong, "sac", env="Pendulum-v1", steps=20) == 0
    box = TrainedPolicy.load(wrong / "checkpoints" / "last.pt")
    box.env_spec = policy.env_spec  # a Box-observation policy asked to act in DictPendulum
    with pytest.raises(SpaceMismatchError, match="observation space"):
        box.make_env()
