"""Observation flattening order, the replay buffer ring, and terminated-vs-truncated storage."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch
from agent_envs import DICT_PENDULUM
from resprect_agent.config import Config
from resprect_agent.core.buffer import ReplayBuffer
from resprect_agent.core.flatten import ObsFlattener
from resprect_agent.core.loop import Trainer
from resprect_agent.core.sac import SAC
from resprect_agent.errors import EnvSetupError

CPU = torch.device("cpu")


def test_dict_keys_flatten_in_sorted_order() -> None:
    space = gym.spaces.Dict(
        {
            "touch": gym.spaces.Box(0, 1, (5,)),
            "cartesian": gym.spaces.Box(-1, 1, (6,)),
            "joints": gym.spaces.Box(-1, 1, (3, 3)),
        }
    )
    f = ObsFlattener(space)
    assert list(f.shapes) == ["cartesian", "joints", "touch"] and f.dim == 20
    obs = {"touch": np.full(5, 3.0), "joints": np.full((3, 3), 2.0), "cartesian": np.ones(6)}
    flat = f(obs)
    np.testing.assert_array_equal(flat, [1] * 6 + [2] * 9 + [3] * 5)
    np.testing.assert_array_equal(f.indices_without("joints"), [*range(6), *range(15, 20)])


def test_non_box_entries_are_refused() -> None:
    with pytest.raises(EnvSetupError, match="'mode' is Discrete"):
        ObsFlattener(gym.spaces.Dict({"mode": gym.spaces.Discrete(3)}))


def test_ring_buffer_overwrites_oldest_and_round_trips() -> None:
    buf = ReplayBuffer(3, 2, 1, CPU)
    for i in range(5):
        buf.add(np.full(2, i), np.full(1, -i), i, np.full(2, i + 1), i == 4)
    assert len(buf) == 3 and buf.pos == 2
    assert sorted(buf.rewards.tolist()) == [2.0, 3.0, 4.0]
    batch = buf.sample(64)
    assert batch.obs.shape == (64, 2) and batch.actions.shape == (64, 1)
    torch.testing.assert_close(batch.next_obs, batch.obs + 1)
    torch.testing.assert_close(batch.terminated, (batch.rewards == 4).float())
    other = ReplayBuffer(3, 2, 1, CPU)
    other.load_state_dict(buf.state_dict())
    for name in ("obs", "actions", "rewards", "next_obs", "terminated"):
        torch.testing.assert_close(getattr(other, name), getattr(buf, name))
    assert (other.pos, other.size) == (buf.pos, buf.size)


def test_truncated_episodes_are_stored_as_not_terminated() -> None:
    env = gym.make(DICT_PENDULUM)  # 100-step episodes that only ever truncate
    config = Config(hidden_sizes=(8,), batch_size=4, train_freq=50, gradient_steps=1)
    f = ObsFlattener(env.observation_space)
    agent = SAC(f.dim, env.action_space.low, env.action_space.high, config, CPU)
    trainer = Trainer(agent, env, ReplayBuffer(500, f.dim, 1, CPU), f, config)
    trainer.reset(seed=0)
    trainer.collect(250)
    assert trainer.episodes == 2 and len(trainer.buffer) == 250
    assert trainer.buffer.terminated.sum() == 0
    # next_obs of the last step of episode 1 is its final observation, not the next reset's
    assert not torch.equal(trainer.buffer.next_obs[99], trainer.buffer.obs[100])
    torch.testing.assert_close(trainer.buffer.next_obs[98], trainer.buffer.obs[99])
