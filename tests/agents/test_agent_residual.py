"""Residual mechanics of ``residual`` and ``resprect`` (docs/task.md section 7), checked by hand."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
import torch
from agent_envs import DICT_PENDULUM, base_checkpoint  # noqa: F401 (fixture)
from resprect_agent.config import from_dict
from resprect_agent.core.buffer import Batch
from resprect_agent.core.checkpoint import load_checkpoint
from resprect_agent.core.flatten import ObsFlattener
from resprect_agent.errors import ConfigError
from resprect_agent.methods import Context, get_method
from resprect_agent.methods.base_policy import BasePolicy

CPU = torch.device("cpu")


class Recorder(gym.Wrapper):
    """Remembers the last action that reached the inner env."""

    def step(self, action):
        self.executed = np.array(action)
        return self.env.step(action)


def build(method_name: str, base_path):
    base = load_checkpoint(base_path)
    config = from_dict(base.config, "base")
    ctx = Context(config, CPU, 0, lambda obj: gym.make(DICT_PENDULUM), base)
    method = get_method(method_name)
    recorder = Recorder(gym.make(DICT_PENDULUM))
    env = method.wrap_env(recorder, ctx)
    flatten = ObsFlattener(env.observation_space)
    agent = method.make_agent(flatten, env, ctx)
    method.warm_start(agent, flatten, env, ctx)
    return agent, env, recorder, flatten, base


def method_and_context(method_name: str, base_path, **config_values):
    """The method and a context whose config is the base's with ``config_values`` changed."""
    base = load_checkpoint(base_path)
    base.config = {**base.config, **config_values}
    config = from_dict(base.config, "base")
    ctx = Context(config, CPU, 0, lambda obj: gym.make(DICT_PENDULUM), base)
    return get_method(method_name), ctx


def hand_batch(n: int = 16) -> Batch:
    """Layout (sorted keys): angle (0, 1), pretrained_output (2), velocity (3)."""
    g = torch.Generator().manual_seed(0)
    obs, next_obs = torch.randn(n, 4, generator=g), torch.randn(n, 4, generator=g)
    obs[:, 2] = torch.linspace(-0.9, 0.9, n)  # base actions near the bounds, so clipping acts
    next_obs[:, 2] = torch.linspace(0.9, -0.9, n)
    actions = torch.linspace(-0.8, 0.8, n)[:, None]
    return Batch(obs, actions, torch.randn(n, generator=g), next_obs, torch.zeros(n))


def record_inputs(critic) -> list[torch.Tensor]:
    """Record every input the update feeds to this critic's ``q`` (what its networks see)."""
    seen: list[torch.Tensor] = []
    q = critic.q

    def recording(x: torch.Tensor, *args):
        seen.append(x.detach().clone())
        return q(x, *args)

    critic.q = recording
    return seen


def without_base(obs: torch.Tensor) -> torch.Tensor:
    return obs[:, [0, 1, 3]]


def total(obs: torch.Tensor, residual: torch.Tensor) -> torch.Tensor:
    return torch.clamp(obs[:, 2:3] + residual, -1.0, 1.0)


@pytest.mark.parametrize("method", ["residual", "resprect"])
def test_zero_residual_executes_the_base_action(method, base_checkpoint) -> None:  # noqa: F811
    agent, env, recorder, flatten, base = build(method, base_checkpoint)
    with torch.no_grad():
        agent.actor.mean.weight.zero_()
        agent.actor.mean.bias.zero_()
    policy = BasePolicy(base, CPU)
    obs, _ = env.reset(seed=0)
    for _ in range(5):
        base_action = policy({k: v for k, v in obs.items() if k != "pretrained_output"})
        np.testing.assert_array_equal(obs["pretrained_output"], base_action)
        residual = agent.act(flatten(obs), deterministic=True)
        np.testing.assert_array_equal(residual, 0.0)
        obs, *_ = env.step(residual)
        np.testing.assert_allclose(recorder.executed, base_action)
    env.step(np.array([1.5], np.float32))
    np.testing.assert_allclose(recorder.executed, np.clip(obs["pretrained_output"] + 1.5, -1, 1))


def test_resprect_starts_from_the_base_critics_param_for_param(base_checkpoint) -> None:  # noqa: F811
    agent, _, _, _, base = build("resprect", base_checkpoint)
    for part in ("critic", "critic_target"):
        mine, theirs = getattr(agent, part).state_dict(), getattr(base, part)
        assert mine.keys() == theirs.keys()
        for k in mine:
            torch.testing.assert_close(mine[k], theirs[k], rtol=0, atol=0)
    mine, theirs = agent.critic_optimizer.state_dict(), base.critic_optimizer
    assert mine["state"].keys() == theirs["state"].keys() and len(mine["state"]) > 0
    for i, state in mine["state"].items():
        for k in ("exp_avg", "exp_avg_sq", "step"):
            torch.testing.assert_close(state[k], theirs["state"][i][k], rtol=0, atol=0)
    actor_w = agent.actor.trunk[0].weight
    assert actor_w.shape[1] == base.actor["trunk.0.weight"].shape[1] + 1  # + base action
    assert math.isclose(agent.log_alpha.exp().item(), 0.01, rel_tol=1e-6)
    assert not math.isclose(base.log_alpha.exp().item(), 0.01, rel_tol=1e-6)


def test_resprect_critics_see_state_without_base_and_clipped_total_action(base_checkpoint) -> None:  # noqa: F811
    agent, *_ = build("resprect", base_checkpoint)
    critic_in, target_in = record_inputs(agent.critic), record_inputs(agent.critic_target)
    batch = hand_batch()
    actor_copy = type(agent.actor)(4, -torch.ones(1), torch.ones(1), (32, 32))
    actor_copy.load_state_dict(agent.actor.state_dict())
    torch.manual_seed(5)
    with torch.no_grad():
        next_residual = actor_copy(batch.next_obs)[0]
    torch.manual_seed(5)
    agent.update(batch)
    current, for_actor = critic_in
    (target,) = target_in
    expected = torch.cat([without_base(batch.obs), total(batch.obs, batch.actions)], -1)
    torch.testing.assert_close(current, expected, rtol=0, atol=0)
    clipped = (batch.obs[:, 2:3] + batch.actions).abs() > 1
    assert clipped.any() and (current[:, 3].abs() <= 1).all()
    expected = torch.cat([without_base(batch.next_obs), total(batch.next_obs, next_residual)], -1)
    torch.testing.assert_close(target, expected)
    torch.testing.assert_close(for_actor[:, :3], without_base(batch.obs), rtol=0, atol=0)
    assert (for_actor[:, 3].abs() <= 1).all()


def test_residual_critics_see_base_action_in_state_and_residual_action(base_checkpoint) -> None:  # noqa: F811
    agent, _, _, _, base = build("residual", base_checkpoint)
    assert math.isclose(agent.log_alpha.exp().item(), 0.01, rel_tol=1e-6)
    critic_in = record_inputs(agent.critic)
    batch = hand_batch()
    agent.update(batch)
    torch.testing.assert_close(critic_in[0], torch.cat([batch.obs, batch.actions], -1))
    first = agent.critic.members[0][0].weight
    assert first.shape[1] == 5  # full obs (4) + residual action (1)
    hidden = agent.critic.members[0][2].weight  # same shape as the base's: compare the weights
    assert hidden.shape == base.critic["members.0.2.weight"].shape
    assert not torch.allclose(hidden, base.critic["members.0.2.weight"])


@pytest.mark.parametrize("method", ["residual", "resprect"])
def test_no_gradient_reaches_the_base_policy(method, base_checkpoint) -> None:  # noqa: F811
    agent, env, _, _, base = build(method, base_checkpoint)
    policy = env.base
    obs, _ = env.reset(seed=0)
    x = torch.as_tensor(policy.flatten({k: v for k, v in obs.items() if k != "pretrained_output"}))
    before = policy.actor(x[None])[2].detach().clone()
    for _ in range(3):
        agent.update(hand_batch())
    for name, p in policy.actor.named_parameters():
        assert not p.requires_grad and p.grad is None
        torch.testing.assert_close(p, base.actor[name], rtol=0, atol=0)
    torch.testing.assert_close(policy.actor(x[None])[2], before, rtol=0, atol=0)


@pytest.mark.parametrize("method", ["residual", "resprect"])
def test_residual_init_std_starts_at_the_base_with_that_spread(method, base_checkpoint) -> None:  # noqa: F811
    m, ctx = method_and_context(method, base_checkpoint, residual_init_std=0.05)
    env = m.wrap_env(gym.make(DICT_PENDULUM), ctx)
    flatten = ObsFlattener(env.observation_space)
    agent = m.make_agent(flatten, env, ctx)
    m.warm_start(agent, flatten, env, ctx)
    obs = torch.randn(4000, flatten.dim)
    sampled, _, deterministic = agent.actor(obs)
    assert deterministic.abs().max().item() == 0.0  # base + residual = base
    bound = torch.as_tensor(env.action_space.high)  # the residual's range (residual_scale)
    spread = torch.atanh((sampled / bound).clamp(-0.999, 0.999)).std().item()
    assert 0.045 < spread < 0.055
    loss = agent.update(hand_batch())["actor_loss"]  # the zeroed heads still learn
    assert torch.isfinite(loss) and agent.actor.mean.weight.abs().sum() > 0


@pytest.mark.parametrize("method", ["residual", "resprect"])
def test_residual_scale_bounds_the_residual_not_the_total_action(method, base_checkpoint) -> None:  # noqa: F811
    m, ctx = method_and_context(method, base_checkpoint, residual_scale=0.2)
    recorder = Recorder(gym.make(DICT_PENDULUM))
    env = m.wrap_env(recorder, ctx)
    low, high = recorder.action_space.low, recorder.action_space.high
    np.testing.assert_allclose(env.action_space.high, 0.2 * (high - low) / 2)
    np.testing.assert_allclose(env.action_space.low, -0.2 * (high - low) / 2)
    flatten = ObsFlattener(env.observation_space)
    agent = m.make_agent(flatten, env, ctx)
    sampled, _, deterministic = agent.actor(10 * torch.randn(2000, flatten.dim))
    assert sampled.abs().max().item() <= 0.2 + 1e-6
    assert deterministic.abs().max().item() <= 0.2 + 1e-6
    obs, _ = env.reset(seed=0)
    env.step(env.action_space.high)
    expected = np.clip(obs["pretrained_output"] + 0.2, low, high)
    np.testing.assert_allclose(recorder.executed, expected)
    if method == "resprect":  # the critics clip the total action to the env's range
        torch.testing.assert_close(agent.critic_inputs.high, torch.as_tensor(high))
        torch.testing.assert_close(agent.critic_inputs.low, torch.as_tensor(low))


@pytest.mark.parametrize("max_return", [None, 42.0])
def test_td_target_max_task_takes_the_env_bound(max_return, base_checkpoint) -> None:  # noqa: F811
    m, ctx = method_and_context("resprect", base_checkpoint, td_target_max="task")
    inner = gym.make(DICT_PENDULUM)
    if max_return is not None:  # an env that declares its largest return, as ICubGrasp does
        inner.unwrapped.max_return = max_return
    env = m.wrap_env(inner, ctx)
    agent = m.make_agent(ObsFlattener(env.observation_space), env, ctx)
    assert agent.config.td_target_max == max_return and ctx.config.td_target_max == "task"


@pytest.mark.parametrize("method", ["resprect", "finetune"])
def test_a_base_without_critic_layer_norm_is_refused(method, base_checkpoint) -> None:  # noqa: F811
    base = load_checkpoint(base_checkpoint)
    config = from_dict({**base.config, "critic_layer_norm": True}, "test")
    ctx = Context(config, CPU, 0, lambda obj: gym.make(DICT_PENDULUM), base)
    with pytest.raises(ConfigError, match=r"critic_layer_norm=False, the config has True; add"):
        get_method(method).check_base(ctx)
