"""Checkpoints: exact round trip of networks, optimisers, alpha, buffer, RNG; atomic writes."""

from __future__ import annotations

import random
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch
from agent_envs import DICT_PENDULUM
from resprect_agent.config import Config
from resprect_agent.core import checkpoint as ckpt
from resprect_agent.core.buffer import ReplayBuffer
from resprect_agent.core.flatten import ObsFlattener
from resprect_agent.core.loop import Trainer
from resprect_agent.core.sac import SAC
from resprect_agent.errors import CheckpointError

CPU = torch.device("cpu")
CONFIG = Config(hidden_sizes=(16, 16), batch_size=16, train_freq=4, gradient_steps=2)


def trained() -> tuple[Trainer, gym.Env]:
    env = gym.make(DICT_PENDULUM)
    f = ObsFlattener(env.observation_space)
    agent = SAC(f.dim, env.action_space.low, env.action_space.high, CONFIG, CPU)
    trainer = Trainer(agent, env, ReplayBuffer(1000, f.dim, 1, CPU), f, CONFIG)
    trainer.reset(seed=1)
    trainer.collect(60)
    return trainer, env


def fresh(env: gym.Env) -> Trainer:
    f = ObsFlattener(env.observation_space)
    agent = SAC(f.dim, env.action_space.low, env.action_space.high, CONFIG, CPU)
    return Trainer(agent, env, ReplayBuffer(1000, f.dim, 1, CPU), f, CONFIG)


def save(trainer: Trainer, env: gym.Env, path: Path, buffer: bool = True) -> None:
    contents = ckpt.checkpoint_contents(
        trainer.agent, trainer.buffer if buffer else None, trainer.state_dict(), env, {}
    )
    ckpt.save_checkpoint(path, contents)


def restore(trainer: Trainer, env: gym.Env, path: Path) -> dict:
    contents = ckpt.load_checkpoint(path)
    ckpt.load_agent_state(trainer.agent, contents, ckpt.AGENT_PARTS)
    if contents["buffer"] is not None:
        trainer.buffer.load_state_dict(contents["buffer"])
    trainer.load_state_dict(contents["progress"])
    ckpt.set_rng_states(contents["rng"], env)
    return contents


def assert_same_tensors(a, b) -> None:
    if isinstance(a, torch.Tensor):
        torch.testing.assert_close(a, b, rtol=0, atol=0)
    elif isinstance(a, dict):
        assert a.keys() == b.keys()
        for k in a:
            assert_same_tensors(a[k], b[k])
    elif isinstance(a, list | tuple):
        for x, y in zip(a, b, strict=True):
            assert_same_tensors(x, y)
    else:
        assert a == b


def test_reload_gives_identical_actions_q_values_and_optimiser_state(tmp_path) -> None:
    trainer, env = trained()
    save(trainer, env, tmp_path / "a.pt")
    other = fresh(gym.make(DICT_PENDULUM))
    restore(other, env, tmp_path / "a.pt")
    a, b = trainer.agent, other.agent
    obs = torch.randn(10, trainer.flatten.dim)
    x = torch.cat([obs, torch.rand(10, 1) * 2 - 1], -1)
    for s in obs:
        np.testing.assert_array_equal(a.act(s.numpy(), True), b.act(s.numpy(), True))
    torch.testing.assert_close(a.critic(x), b.critic(x), rtol=0, atol=0)
    torch.testing.assert_close(a.critic_target(x), b.critic_target(x), rtol=0, atol=0)
    for name in ("actor_optimizer", "critic_optimizer", "alpha_optimizer"):
        assert_same_tensors(getattr(a, name).state_dict(), getattr(b, name).state_dict())
    assert a.log_alpha.item() == b.log_alpha.item() and a.updates == b.updates > 0
    assert other.step == trainer.step and len(other.buffer) == len(trainer.buffer) == 60
    assert_same_tensors(other.buffer.transitions(), trainer.buffer.transitions())


def test_training_after_reload_continues_bit_for_bit(tmp_path) -> None:
    trainer, env = trained()
    save(trainer, env, tmp_path / "a.pt")
    env2 = gym.make(DICT_PENDULUM)
    env2.reset(seed=5)  # another episode state: the reload must not depend on it
    other = fresh(env2)
    states = restore(other, env2, tmp_path / "a.pt")["rng"]
    other.reset()
    other.collect(40)
    ckpt.set_rng_states(states, env)
    trainer.reset()
    trainer.collect(40)
    for p, q in zip(trainer.agent.actor.parameters(), other.agent.actor.parameters(), strict=True):
        torch.testing.assert_close(p, q, rtol=0, atol=0)
    assert trainer.agent.updates == other.agent.updates


def test_rng_states_round_trip() -> None:
    env = gym.make(DICT_PENDULUM)
    env.reset(seed=3)
    states = ckpt.rng_states(env)
    draws = (random.random(), np.random.rand(), torch.rand(1).item(), env.action_space.sample()[0])
    ckpt.set_rng_states(states, env)
    again = (random.random(), np.random.rand(), torch.rand(1).item(), env.action_space.sample()[0])
    assert draws == again


def test_save_buffer_false_leaves_the_buffer_out(tmp_path) -> None:
    env = gym.make(DICT_PENDULUM)
    env.reset(seed=0)
    trainer = fresh(env)
    save(trainer, env, tmp_path / "a.pt", buffer=False)
    assert ckpt.load_checkpoint(tmp_path / "a.pt")["buffer"] is None


def test_a_failed_write_keeps_the_old_file_and_leaves_no_temp(tmp_path, monkeypatch) -> None:
    trainer, env = trained()
    path = tmp_path / "last.pt"
    save(trainer, env, path)
    old = path.read_bytes()

    def broken_save(obj, f) -> None:
        f.write(b"half a checkp")
        raise OSError("disk full")

    monkeypatch.setattr(ckpt.torch, "save", broken_save)
    with pytest.raises(OSError, match="disk full"):
        save(trainer, env, path)
    assert path.read_bytes() == old
    assert [p.name for p in tmp_path.iterdir()] == ["last.pt"]


@pytest.mark.parametrize("damage", ["truncate", "garbage", "missing", "foreign"])
def test_corrupt_checkpoints_give_one_line_errors_naming_the_file(tmp_path, damage) -> None:
    env = gym.make(DICT_PENDULUM)
    env.reset(seed=0)
    trainer = fresh(env)
    path = tmp_path / "c.pt"
    save(trainer, env, path)
    if damage == "truncate":
        path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])
    elif damage == "garbage":
        path.write_bytes(b"not a checkpoint at all")
    elif damage == "missing":
        path.unlink()
    else:
        torch.save({"weights": torch.zeros(2)}, path)
    with pytest.raises(CheckpointError, match=str(path)) as err:
        ckpt.load_checkpoint(path)
    assert "\n" not in str(err.value)


def contents_of(trainer: Trainer, env: gym.Env) -> dict:
    return ckpt.checkpoint_contents(trainer.agent, None, trainer.state_dict(), env, {})


def test_a_save_keeps_the_checkpoint_before_it_as_previous(tmp_path) -> None:
    trainer, env = trained()
    last, previous = tmp_path / ckpt.LAST, tmp_path / ckpt.PREVIOUS
    ckpt.save_checkpoint(last, contents_of(trainer, env), previous)
    assert not previous.exists()
    first = last.read_bytes()
    trainer.collect(20)
    ckpt.save_checkpoint(last, contents_of(trainer, env), previous)
    assert previous.read_bytes() == first
    assert ckpt.load_checkpoint(last)["progress"]["step"] == 80
    assert sorted(p.name for p in last.parent.iterdir()) == ["last.pt", "previous.pt"]


@pytest.mark.parametrize("damage", ["truncate", "missing"])  # missing: killed between the renames
def test_resuming_falls_back_to_the_previous_checkpoint(tmp_path, damage) -> None:
    trainer, env = trained()
    last, previous = tmp_path / ckpt.LAST, tmp_path / ckpt.PREVIOUS
    ckpt.save_checkpoint(last, contents_of(trainer, env), previous)
    trainer.collect(20)
    ckpt.save_checkpoint(last, contents_of(trainer, env), previous)
    if damage == "truncate":
        last.write_bytes(last.read_bytes()[:5000])
    else:
        last.unlink()
    contents, note = ckpt.load_resumable(tmp_path)
    assert contents["progress"]["step"] == 60
    assert note.startswith("warning: checkpoint ") and str(last) in note and "\n" not in note
    assert "resuming from previous.pt, the checkpoint before it" in note
    assert sorted(p.name for p in last.parent.iterdir()) == ["last.pt"]  # the good one, renamed
    assert ckpt.load_resumable(tmp_path)[1] is None


def test_resuming_with_both_checkpoints_unreadable_names_both(tmp_path) -> None:
    last, previous = tmp_path / ckpt.LAST, tmp_path / ckpt.PREVIOUS
    last.parent.mkdir()
    last.write_bytes(b"junk")
    previous.write_bytes(b"junk too")
    with pytest.raises(CheckpointError) as err:
        ckpt.load_resumable(tmp_path)
    assert str(last) in str(err.value) and str(previous) in str(err.value)
    assert "\n" not in str(err.value)
