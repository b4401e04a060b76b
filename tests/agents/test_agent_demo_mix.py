"""Demonstrations in a buffer of their own: a fixed share of each batch, kept and checkpointed."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from agent_envs import TINY
from resprect_agent.config import Config
from resprect_agent.core.buffer import Batch, ReplayBuffer
from resprect_agent.core.checkpoint import load_checkpoint
from resprect_agent.core.demo_mix import DemonstrationMix
from resprect_agent.core.sac import SAC
from resprect_agent.errors import ConfigError
from resprect_agent.train import main

CPU = torch.device("cpu")


def filled(n: int, value: float, capacity: int = 50) -> ReplayBuffer:
    """A buffer of ``n`` one-step episodes whose observations and actions all equal ``value``."""
    buffer = ReplayBuffer(capacity, 2, 1, CPU)
    for i in range(n):
        obs = np.array([value, i], dtype=np.float32)
        buffer.add(obs, np.array([value]), value, obs + 0.5, True)
    return buffer


def test_a_batch_starts_with_its_share_of_demonstration_rows() -> None:
    mix = DemonstrationMix(filled(0, 1.0, capacity=100), filled(20, -1.0), demo_share=0.25)
    assert mix.sample(8).demos == 8  # nothing of the agent's own yet: all demonstrations
    for i in range(30):
        mix.add(np.array([1.0, i]), np.array([1.0]), 1.0, np.array([1.0, i + 0.5]), True)
    batch = mix.sample(40)
    assert batch.demos == 10 and len(mix) == 50
    torch.testing.assert_close(batch.actions[:10], torch.full((10, 1), -1.0))
    torch.testing.assert_close(batch.actions[10:], torch.full((30, 1), 1.0))
    torch.testing.assert_close(batch.next_obs[:, 1], batch.obs[:, 1] + 0.5)


def test_demonstrations_outlive_the_online_buffer_wrapping() -> None:
    mix = DemonstrationMix(filled(0, 1.0, capacity=10), filled(5, -1.0), demo_share=0.5)
    for i in range(100):
        mix.add(np.array([1.0, i]), np.array([1.0]), 1.0, np.array([1.0, i + 0.5]), True)
    assert len(mix.demos) == 5 and len(mix.online) == 5  # one-step episodes: 2 slots each
    assert (mix.sample(64).actions[:32] == -1.0).all()


def test_state_dict_round_trip_restores_both_buffers() -> None:
    mix = DemonstrationMix(filled(7, 1.0), filled(4, -1.0), demo_share=0.5)
    again = DemonstrationMix(filled(0, 1.0), filled(0, -1.0), demo_share=0.5)
    again.load_state_dict(mix.state_dict())
    assert (len(again.online), len(again.demos)) == (7, 4)
    torch.testing.assert_close(again.demos.transitions().obs, mix.demos.transitions().obs)


@pytest.mark.parametrize("share", [0.0, 1.0, -0.2])
def test_a_share_outside_0_1_is_refused(share: float) -> None:
    with pytest.raises(ConfigError, match=r"demo_batch_share is .* set it between 0 and 1"):
        DemonstrationMix(filled(0, 1.0), filled(1, -1.0), demo_share=share)


def test_bc_weight_without_demonstration_rows_is_a_one_line_error(tmp_path, capsys) -> None:
    args = ["--method", "gpayn", "--env", "Pendulum-v1", "--out", str(tmp_path), *TINY]
    code = main([*args, "--set", "demo_batch_share=0", "--set", "bc_weight=0.4"])
    err = capsys.readouterr().err
    assert code == 2 and "bc_weight needs demonstration rows" in err and err.count("\n") == 1


def test_gpayn_checkpoints_its_demonstrations_apart(tmp_path) -> None:
    """On the iCub env: the prefill lands in the demonstration buffer and survives a resume."""
    pytest.importorskip("icub_grasp_env")
    common = ["--method", "gpayn", "--obj", "mustard_bottle", "--out", str(tmp_path), *TINY]
    small = ["--max-episode-steps", "40", "--set", "gpayn_demo_transitions=60"]
    assert main([*common, *small, "--total-timesteps", "50", "--set", "eval_every=50"]) == 0
    buffer = load_checkpoint(tmp_path / "checkpoints" / "last.pt").buffer
    assert len(buffer["demos"]["positions"]) == 60 and len(buffer["online"]["positions"]) == 50
    assert main([*common, "--resume", "--total-timesteps", "80"]) == 0
    buffer = load_checkpoint(tmp_path / "checkpoints" / "last.pt").buffer
    assert len(buffer["demos"]["positions"]) == 60 and len(buffer["online"]["positions"]) == 80


def test_clone_fits_the_actor_to_the_batch_actions_and_leaves_the_critics() -> None:
    torch.manual_seed(0)
    agent = SAC(4, -np.ones(2), np.ones(2), Config(hidden_sizes=(32, 32)), CPU)
    obs = torch.randn(64, 4)
    batch = Batch(obs, torch.tanh(obs[:, :2] * 2), torch.zeros(64), obs, torch.zeros(64))
    critic = [p.clone() for p in agent.critic.parameters()]
    first = float(agent.clone(batch))
    for _ in range(300):
        last = float(agent.clone(batch))
    assert last < 0.1 * first
    for before, after in zip(critic, agent.critic.parameters(), strict=True):
        torch.testing.assert_close(before, after)


def test_gpayn_pretrains_its_actor_before_the_first_env_step(tmp_path) -> None:
    """Cloning steps are not SAC updates: TINY's 2 gradient steps every 5 env steps remain."""
    pytest.importorskip("icub_grasp_env")
    args = ["--method", "gpayn", "--obj", "mustard_bottle", "--out", str(tmp_path), *TINY]
    small = ["--max-episode-steps", "40", "--set", "gpayn_demo_transitions=60"]
    pretrain = ["--set", "gpayn_pretrain_steps=25", "--total-timesteps", "40"]
    assert main([*args, *small, *pretrain, "--set", "eval_every=40"]) == 0
    checkpoint = load_checkpoint(tmp_path / "checkpoints" / "last.pt")
    assert checkpoint.updates == 16
    assert checkpoint.actor_optimizer["state"][0]["step"] == 25 + 16


def test_evaluate_policy_trains_the_critics_alone() -> None:
    torch.manual_seed(0)
    agent = SAC(4, -np.ones(2), np.ones(2), Config(hidden_sizes=(32, 32), gamma=0.5), CPU)
    obs = torch.randn(64, 4)
    batch = Batch(obs, torch.rand(64, 2) * 2 - 1, torch.ones(64), obs, torch.ones(64))
    actor = [p.clone() for p in agent.actor.parameters()]
    target = [p.clone() for p in agent.critic_target.parameters()]
    alpha = agent.log_alpha.clone()
    first = float(agent.evaluate_policy(batch))
    for _ in range(600):
        last = float(agent.evaluate_policy(batch))
    assert last < 0.1 * first  # terminal transitions of reward 1: Q -> 1
    q = agent.critic(torch.cat([batch.obs, batch.actions], 1))
    assert float((q - 1).abs().mean()) < 0.1
    for before, after in zip(actor, agent.actor.parameters(), strict=True):
        torch.testing.assert_close(before, after)
    assert not torch.equal(target[0], next(agent.critic_target.parameters()))
    assert torch.equal(alpha, agent.log_alpha)
