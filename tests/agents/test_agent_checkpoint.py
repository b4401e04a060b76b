"""Checkpoints: exact round trip of networks, optimisers, alpha, buffer, RNG; atomic writes;
the records' fields through their files."""

from __future__ import annotations

import dataclasses
import random
import re
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
import torch
from agent_envs import DICT_PENDULUM
from resprect_agent.config import Config, to_dict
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


def run_of(env: gym.Env) -> ckpt.Run:
    spaces = ckpt.Spaces.of(ObsFlattener(env.observation_space), env.action_space)
    return ckpt.Run(method="sac", config=to_dict(CONFIG), env_spec={}, spaces=spaces, base=None)


def record_of(trainer: Trainer, env: gym.Env, buffer: bool = False) -> ckpt.Checkpoint:
    kept = trainer.buffer if buffer else None
    return ckpt.Checkpoint.of(run_of(env), trainer.agent, kept, trainer.state_dict(), 1.5, env)


def save(trainer: Trainer, env: gym.Env, path: Path, buffer: bool = True) -> None:
    record_of(trainer, env, buffer).save(path)


def restore(trainer: Trainer, env: gym.Env, path: Path) -> ckpt.Checkpoint:
    record = ckpt.load_checkpoint(path)
    assert isinstance(record, ckpt.Checkpoint)
    record.load_agent(trainer.agent)
    if record.buffer is not None:
        trainer.buffer.load_state_dict(record.buffer)
    trainer.load_state_dict(record.trainer)
    ckpt.set_rng_states(record.rng, env)
    return record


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
    states = restore(other, env2, tmp_path / "a.pt").rng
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
    assert ckpt.load_checkpoint(tmp_path / "a.pt").buffer is None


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


def test_a_save_keeps_the_checkpoint_before_it_as_previous(tmp_path) -> None:
    trainer, env = trained()
    last, previous = tmp_path / ckpt.LAST, tmp_path / ckpt.PREVIOUS
    record_of(trainer, env).save(last, previous)
    assert not previous.exists()
    first = last.read_bytes()
    trainer.collect(20)
    record_of(trainer, env).save(last, previous)
    assert previous.read_bytes() == first
    assert ckpt.load_checkpoint(last).step == 80
    assert sorted(p.name for p in last.parent.iterdir()) == ["last.pt", "previous.pt"]


@pytest.mark.parametrize("damage", ["truncate", "missing"])  # missing: killed between the renames
def test_resuming_falls_back_to_the_previous_checkpoint(tmp_path, damage) -> None:
    trainer, env = trained()
    last, previous = tmp_path / ckpt.LAST, tmp_path / ckpt.PREVIOUS
    record_of(trainer, env).save(last, previous)
    trainer.collect(20)
    record_of(trainer, env).save(last, previous)
    if damage == "truncate":
        last.write_bytes(last.read_bytes()[:5000])
    else:
        last.unlink()
    record, note = ckpt.load_resumable(tmp_path)
    assert record.step == 60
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


def records(trainer: Trainer, env: gym.Env) -> dict[str, ckpt.Checkpoint | ckpt.PPOCheckpoint]:
    """A SAC checkpoint with a base and its buffer, and a ppo one."""
    run = run_of(env)
    actor = trainer.agent.actor.state_dict()
    base = ckpt.BaseActor(actor=actor, config=run.config, spaces=run.spaces)
    sac = ckpt.Checkpoint.of(
        dataclasses.replace(run, method="resprect", base=base),
        trainer.agent,
        trainer.buffer,
        trainer.state_dict(),
        1.5,
        env,
    )
    ppo = ckpt.PPOCheckpoint(
        **dataclasses.replace(run, method="ppo").kwargs(),
        ppo={"actor_state_dict": {"mlp.0.weight": torch.randn(4, 3)}, "iter": 2},
        step=64,
        episodes=3,
        recent=[[-12.5, 20, False, "time_limit"]],
        wall_time=2.5,
        rng=ckpt.rng_states(None),
    )
    return {"sac": sac, "ppo": ppo}


def plain(value: Any) -> Any:
    """A field's value as its file holds it (nested records as their dicts)."""
    return value.to_dict() if hasattr(value, "to_dict") else value


def test_every_field_of_a_record_loads_back_equal(tmp_path) -> None:
    trainer, env = trained()
    loaded = {}
    for name, record in records(trainer, env).items():
        record.save(tmp_path / f"{name}.pt")
        loaded[name] = ckpt.load_checkpoint(tmp_path / f"{name}.pt")
        assert type(loaded[name]) is type(record)
        for field in dataclasses.fields(record):
            mine, saved = getattr(loaded[name], field.name), getattr(record, field.name)
            assert_same_tensors(plain(mine), plain(saved))
    assert loaded["sac"].step == 60 and loaded["ppo"].step == 64


@pytest.mark.parametrize(
    ("kind", "field"),
    [
        ("sac", "method"),
        ("sac", "actor"),
        ("sac", "progress.trainer"),
        ("sac", "spaces.obs"),
        ("sac", "base.spaces.action_low"),
        ("ppo", "ppo"),
        ("ppo", "progress.recent"),
    ],
)
def test_a_checkpoint_missing_a_field_is_a_one_line_error_naming_it(tmp_path, kind, field) -> None:
    env = gym.make(DICT_PENDULUM)
    env.reset(seed=0)
    contents = records(fresh(env), env)[kind].to_dict()
    *tables, key = field.split(".")
    table = contents
    for name in tables:
        table = table[name]
    del table[key]
    path = tmp_path / "c.pt"
    torch.save(contents, path)
    message = re.escape(f"checkpoint {path} lacks the field '{field}'")
    with pytest.raises(CheckpointError, match=message) as err:
        ckpt.load_checkpoint(path)
    assert "\n" not in str(err.value)


def test_a_ppo_checkpoint_where_a_sac_actor_is_needed_is_a_one_line_error(tmp_path) -> None:
    env = gym.make(DICT_PENDULUM)
    env.reset(seed=0)
    records(fresh(env), env)["ppo"].save(tmp_path / "ppo.pt")
    with pytest.raises(CheckpointError, match="is a ppo run's, without a SAC actor") as err:
        ckpt.Checkpoint.load(tmp_path / "ppo.pt")
    assert "\n" not in str(err.value)
