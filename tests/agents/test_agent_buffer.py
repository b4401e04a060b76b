"""Observation flattening order; the replay buffer: one slot per observation, its ring, sampling."""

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
from resprect_agent.errors import CheckpointError, ConfigError, EnvSetupError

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


Transition = tuple[float, float, float, float, float]  # obs id, action, reward, next id, terminated


def episodes(lengths: list[int], dim: int = 3) -> list[tuple]:
    """add() arguments of episodes of these lengths, every observation a distinct constant vector;
    odd episodes end terminated, even ones truncated (the next obs is a fresh reset)."""
    steps, obs_id, action = [], 0.0, 0.0
    for e, length in enumerate(lengths):
        for t in range(length):
            terminated = t == length - 1 and e % 2 == 1
            obs, next_obs = np.full(dim, obs_id), np.full(dim, obs_id + 1)
            steps.append((obs, np.full(1, action), obs_id / 2, next_obs, terminated))
            obs_id, action = obs_id + 1, action + 1
        obs_id += 1  # the reset observation differs from the final one
    return steps


def key(obs, action, reward, next_obs, terminated) -> Transition:
    """A transition as comparable numbers (its observations are constant vectors)."""
    return (float(obs[0]), float(action[0]), float(reward), float(next_obs[0]), float(terminated))


def rows(batch) -> list[Transition]:
    """The transitions of a Batch, checking each observation vector is constant."""
    for x in (batch.obs, batch.next_obs):
        torch.testing.assert_close(x, x[:, :1].expand_as(x))
    return [
        key(*t)
        for t in zip(
            *(batch.obs, batch.actions, batch.rewards, batch.next_obs, batch.terminated),
            strict=True,
        )
    ]


def live(added: list[tuple], capacity: int) -> list[Transition]:
    """The newest transitions whose slots fit in capacity + 1: one per transition, one per
    episode end among them, one for the newest next_obs."""
    kept: list[tuple] = []
    for step in reversed(added):
        ends = sum(
            not np.array_equal(a[3], b[0]) for a, b in zip([step, *kept], kept, strict=False)
        )
        if len(kept) + 2 + ends > capacity + 1:
            break
        kept.insert(0, step)
    return [key(*t) for t in kept]


def test_ring_buffer_overwrites_oldest_and_round_trips() -> None:
    buf = ReplayBuffer(3, 2, 1, CPU)
    for i in range(5):
        buf.add(np.full(2, i), np.full(1, -i), i, np.full(2, i + 1), i == 4)
    assert len(buf) == 3
    assert buf.transitions().rewards.tolist() == [2.0, 3.0, 4.0]
    batch = buf.sample(64)
    assert batch.obs.shape == (64, 2) and batch.actions.shape == (64, 1)
    assert batch.rewards.shape == batch.terminated.shape == (64,)
    torch.testing.assert_close(batch.next_obs, batch.obs + 1)
    torch.testing.assert_close(batch.terminated, (batch.rewards == 4).float())
    other = ReplayBuffer(3, 2, 1, CPU)
    other.load_state_dict(buf.state_dict())
    for a, b in zip(other.transitions(), buf.transitions(), strict=True):
        torch.testing.assert_close(a, b, rtol=0, atol=0)


@pytest.mark.parametrize("capacity", [1, 4, 10])
def test_next_obs_is_the_added_one_at_episode_ends_and_across_the_wrap(capacity: int) -> None:
    lengths = [3, 1, 4, 2, 6, 1, 1, 5, 3, 9, 2]
    added, seen = episodes(lengths), set()
    buf = ReplayBuffer(capacity, 3, 1, CPU)
    for i, step in enumerate(added):
        buf.add(*step)
        expected = live(added[: i + 1], capacity)
        assert rows(buf.transitions()) == expected and len(buf) <= capacity
        assert set(rows(buf.sample(32))) <= set(expected)
        seen.update(expected)
    last_steps = {key(*added[i - 1]) for i in np.cumsum(lengths)}  # terminated and truncated
    assert last_steps <= seen


def n_step_reference(kept: list[Transition], n: int, gamma: float) -> list[Transition]:
    """Each transition's n-step row, computed the slow way from the live transitions."""
    out = []
    for i, (obs, action, _, _, _) in enumerate(kept):
        ret, steps, last = 0.0, 0, kept[i]
        for k in range(i, min(i + n, len(kept))):
            if k > i and (kept[k - 1][3] != kept[k][0] or kept[k - 1][4]):
                break
            ret, steps, last = ret + gamma**steps * kept[k][2], steps + 1, kept[k]
        out.append((obs, action, ret, last[3], last[4], steps))
    return out


@pytest.mark.parametrize(("capacity", "n"), [(4, 3), (10, 3), (10, 1), (30, 5)])
def test_n_step_rows_sum_the_rewards_of_the_episode_and_stop_at_its_end(
    capacity: int, n: int
) -> None:
    lengths, gamma = [3, 1, 4, 2, 6, 1, 1, 5, 3, 9, 2], 0.9
    added = episodes(lengths)
    buf = ReplayBuffer(capacity, 3, 1, CPU)
    for i, step in enumerate(added):
        buf.add(*step)
        expected = n_step_reference(live(added[: i + 1], capacity), n, gamma)
        batch = buf.n_step_rows(torch.arange(len(buf)), n, gamma)
        got = [(*t, int(h)) for t, h in zip(rows(batch), batch.horizon, strict=True)]
        assert [t[:2] + t[3:] for t in got] == [t[:2] + t[3:] for t in expected]
        np.testing.assert_allclose([t[2] for t in got], [t[2] for t in expected], rtol=1e-6)
    assert buf.sample(16).horizon is None  # one-step rows by default
    agent = SAC(3, -np.ones(1), np.ones(1), Config(hidden_sizes=(8,), n_step=n), CPU)
    batch = agent.minibatch(buf, 64)  # the agent's minibatches follow its config
    assert (batch.horizon is None) == (n == 1) and len(batch.obs) == 64
    if n > 1:
        assert batch.horizon.min() >= 1 and batch.horizon.max() <= n


def test_n_step_rows_stop_at_a_termination_even_where_the_next_episode_shares_its_slot() -> None:
    buf = ReplayBuffer(8, 2, 1, CPU)
    for i in range(4):  # two 2-step episodes, the second starting where the first ended
        buf.add(np.full(2, i), np.full(1, i), 1.0, np.full(2, i + 1), i == 1)
    batch = buf.n_step_rows(torch.arange(4), 3, 0.5)
    assert batch.horizon.tolist() == [2.0, 1.0, 2.0, 1.0]
    assert batch.rewards.tolist() == [1.5, 1.0, 1.5, 1.0]
    assert batch.next_obs[:, 0].tolist() == [2.0, 2.0, 4.0, 4.0]
    assert batch.terminated.tolist() == [1.0, 1.0, 0.0, 0.0]


def test_a_reset_to_the_final_observation_shares_its_slot() -> None:
    buf = ReplayBuffer(4, 2, 1, CPU)
    for i in range(4):  # two 2-step episodes, the second starting where the first ended
        buf.add(np.full(2, i), np.full(1, i), 0.0, np.full(2, i + 1), i == 1)
    assert len(buf) == 4  # no slot lost at the episode end
    assert rows(buf.transitions()) == [(i, i, 0, i + 1, i == 1) for i in range(4)]


def test_one_slot_per_observation_halves_the_memory() -> None:
    capacity, obs_dim, act_dim = 1000, 5120, 15
    buf = ReplayBuffer(capacity, obs_dim, act_dim, CPU)
    tensors = {t.data_ptr(): t for t in vars(buf).values() if isinstance(t, torch.Tensor)}
    stored = sum(t.numel() * t.element_size() for t in tensors.values())
    per_slot = 4 * (obs_dim + act_dim + 2)
    assert stored <= (capacity + 1) * per_slot + 8 * capacity
    assert stored < 0.51 * capacity * 4 * (2 * obs_dim + act_dim + 2)  # obs and next_obs rows


def test_samples_are_uniform_over_the_live_transitions() -> None:
    buf = ReplayBuffer(50, 3, 1, CPU)
    for step in episodes([7, 3, 12, 1, 9] * 4):
        buf.add(*step)
    expected = rows(buf.transitions())
    torch.manual_seed(0)
    counts: dict[Transition, int] = {}
    for _ in range(100):
        for t in rows(buf.sample(len(expected) * 20)):
            counts[t] = counts.get(t, 0) + 1
    assert sorted(counts) == sorted(expected)
    mean = np.mean(list(counts.values()))
    assert all(0.85 * mean < c < 1.15 * mean for c in counts.values())  # each expected 2000


def test_state_dict_round_trip_samples_and_evicts_alike() -> None:
    added = episodes([5, 2, 8, 3, 6, 4])
    buf, other = ReplayBuffer(12, 3, 1, CPU), ReplayBuffer(12, 3, 1, CPU)
    for step in added[:20]:
        buf.add(*step)
    state = buf.state_dict()
    kept = buf.transitions()
    ends = int((kept.next_obs[:-1] != kept.obs[1:]).any(1).sum())
    assert ends == 2 and len(state["rows"]) == len(buf) + 1 + ends  # only the slots it spans
    other.load_state_dict(state)
    for step in added[20:]:
        for b in (buf, other):
            b.add(*step)
        torch.manual_seed(3)
        a = buf.sample(16)
        torch.manual_seed(3)
        for x, y in zip(a, other.sample(16), strict=True):
            torch.testing.assert_close(x, y, rtol=0, atol=0)
    with pytest.raises(CheckpointError, match=r"spans 13 slots.*buffer_size of at least 12"):
        ReplayBuffer(8, 3, 1, CPU).load_state_dict(state)
    with pytest.raises(CheckpointError, match="older layout"):
        other.load_state_dict({"pos": 0, "size": 0, "obs": torch.zeros(0, 3)})


def test_bad_capacity_and_empty_sampling_are_refused() -> None:
    with pytest.raises(ConfigError, match="set buffer_size >= 1"):
        ReplayBuffer(0, 3, 1, CPU)
    with pytest.raises(ValueError, match="empty replay buffer"):
        ReplayBuffer(5, 3, 1, CPU).sample(4)


def test_a_buffer_larger_than_the_free_memory_is_refused_before_allocating(monkeypatch) -> None:
    from resprect_agent.core import buffer

    assert buffer.available_bytes(CPU) > 0  # /proc/meminfo read on this machine
    monkeypatch.setattr(buffer, "available_bytes", lambda device: 10**6)
    # 1001 rows of 5 + 2 floats and a position: 36 bytes each, 36,036 in all, fits
    assert len(ReplayBuffer(1000, 3, 2, CPU)) == 0
    message = (
        "a replay buffer of 100,000 transitions of 5 floats needs 3.6 MB, cpu has 1.0 MB "
        "available; set buffer_size=22,222 or less"
    )
    with pytest.raises(ConfigError, match=message):
        ReplayBuffer(100_000, 3, 2, CPU)


@pytest.mark.parametrize("capacity", [500, 150])
def test_trainer_stores_consecutive_steps_and_truncated_episodes_as_not_terminated(
    capacity: int,
) -> None:
    env = gym.make(DICT_PENDULUM)  # 100-step episodes that only ever truncate
    config = Config(hidden_sizes=(8,), batch_size=4, train_freq=50, gradient_steps=1)
    f = ObsFlattener(env.observation_space)
    agent = SAC(f.dim, env.action_space.low, env.action_space.high, config, CPU)
    trainer = Trainer(agent, env, ReplayBuffer(capacity, f.dim, 1, CPU), f, config)
    trainer.reset(seed=0)
    trainer.collect(250)
    kept = min(250, capacity - 1)  # 150 slots: the last 149 steps and the end of episode 2
    assert trainer.episodes == 2 and len(trainer.buffer) == kept
    batch = trainer.buffer.transitions()
    assert batch.terminated.sum() == 0
    ends = {99 - (250 - kept), 199 - (250 - kept)}  # the last steps of episodes 1 and 2
    for i in range(kept - 1):
        # next_obs of an episode's last step is its final observation, not the next reset's
        assert torch.equal(batch.next_obs[i], batch.obs[i + 1]) != (i in ends)
