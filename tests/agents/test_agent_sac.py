"""The SAC core's math: squashed Gaussian log-probability, twin critics, TD target, polyak, alpha"""

from __future__ import annotations

import copy
import math

import gymnasium as gym
import numpy as np
import pytest
import torch
from resprect_agent.config import Config
from resprect_agent.core.buffer import Batch
from resprect_agent.core.networks import Actor, TwinCritic
from resprect_agent.core.sac import SAC

CPU = torch.device("cpu")


def small_agent(**overrides) -> SAC:
    config = Config(hidden_sizes=(16, 16), batch_size=8, **overrides)
    return SAC(4, -2 * np.ones(2), 2 * np.ones(2), config, CPU)


def random_batch(n: int = 8, terminated: float = 0.0) -> Batch:
    g = torch.Generator().manual_seed(3)
    return Batch(
        obs=torch.randn(n, 4, generator=g),
        actions=torch.rand(n, 2, generator=g) * 4 - 2,
        rewards=torch.randn(n, generator=g),
        next_obs=torch.randn(n, 4, generator=g),
        terminated=torch.full((n,), terminated),
    )


def test_actor_log_prob_is_the_change_of_variables_of_a_gaussian() -> None:
    torch.manual_seed(0)
    actor = Actor(4, -2 * torch.ones(2), 2 * torch.ones(2), (16,))
    obs = torch.randn(5, 4)
    torch.manual_seed(1)
    action, log_prob, mean_action = actor(obs)
    h = torch.relu(actor.trunk(obs))
    mean = actor.mean(h)
    log_std = -5 + 3.5 * (torch.tanh(actor.log_std(h)) + 1)
    u = torch.atanh(action / 2)
    expected = torch.distributions.Normal(mean, log_std.exp()).log_prob(u)
    expected = (expected - torch.log(2 * (1 - torch.tanh(u) ** 2) + 1e-6)).sum(-1)
    torch.testing.assert_close(log_prob, expected, atol=1e-3, rtol=1e-3)
    assert action.abs().max() <= 2 and torch.allclose(mean_action, 2 * torch.tanh(mean))


def test_twin_critic_members_are_independent_mlps() -> None:
    critic = TwinCritic(6, (8, 8))
    x = torch.randn(3, 6)
    q = critic(x)
    assert q.shape == (2, 3)
    for k, member in enumerate(critic.members):
        linears = [m for m in member if isinstance(m, torch.nn.Linear)]
        assert [lin.weight.shape for lin in linears] == [(8, 6), (8, 8), (1, 8)]
        h = x
        for i, lin in enumerate(linears):
            h = h @ lin.weight.T + lin.bias
            h = torch.relu(h) if i < 2 else h
        torch.testing.assert_close(q[k], h.squeeze(-1))
    assert not torch.allclose(q[0], q[1])


@pytest.mark.parametrize("terminated", [0.0, 1.0])
@pytest.mark.parametrize("backward", ["manual", "autograd"])
@pytest.mark.parametrize("n_step", [False, True])
@pytest.mark.parametrize("td_target_max", [None, 0.0])
def test_critic_loss_uses_min_of_target_critics_and_entropy_term(
    terminated: float, backward: str, n_step: bool, td_target_max: float | None
) -> None:
    torch.manual_seed(0)
    agent = small_agent(gamma=0.9, backward=backward, td_target_max=td_target_max)
    before = copy.deepcopy(agent)
    batch = random_batch(terminated=terminated)
    horizon = torch.tensor([1.0, 2.0, 3.0, 1.0, 2.0, 3.0, 1.0, 2.0])
    if n_step:  # n-step rows bootstrap with gamma ** (their number of rewards)
        batch = batch._replace(horizon=horizon)
    torch.manual_seed(7)
    losses = agent.update(batch)
    torch.manual_seed(7)
    alpha = math.exp(before.log_alpha.item())
    with torch.no_grad():
        next_a, next_logp, _ = before.actor(batch.next_obs)
        q_next = before.critic_target(torch.cat([batch.next_obs, next_a], -1))
        soft = torch.minimum(q_next[0], q_next[1]) - alpha * next_logp
        discount = 0.9**horizon if n_step else 0.9
        target = batch.rewards + discount * (1 - terminated) * soft
        if td_target_max is not None:  # the bound cuts some of these rows' targets, not all
            assert 0 < int((target > td_target_max).sum()) < len(target)
            target = target.clamp(max=td_target_max)
        q = before.critic(torch.cat([batch.obs, batch.actions], -1))
    expected = ((q[0] - target) ** 2).mean() + ((q[1] - target) ** 2).mean()
    torch.testing.assert_close(losses["critic_loss"], expected)


def test_targets_follow_critics_by_polyak_tau() -> None:
    agent = small_agent(tau=0.25)
    before = copy.deepcopy(agent)
    agent.update(random_batch())
    for old, new, critic in zip(
        before.critic_target.parameters(),
        agent.critic_target.parameters(),
        agent.critic.parameters(),
        strict=True,
    ):
        torch.testing.assert_close(new, 0.75 * old + 0.25 * critic)


def test_alpha_starts_at_its_initial_value_and_falls_when_entropy_exceeds_the_target() -> None:
    agent = small_agent(ent_coef_init=0.2, target_entropy=-50.0)
    assert math.isclose(agent.log_alpha.exp().item(), 0.2, rel_tol=1e-6)
    for _ in range(5):
        agent.update(random_batch())
    assert agent.log_alpha.exp().item() < 0.2


def test_target_entropy_none_means_minus_action_dim() -> None:
    assert small_agent(target_entropy=None).target_entropy == -2.0


def test_a_residual_target_entropy_is_per_unit_of_the_residual_bound() -> None:
    config = Config(hidden_sizes=(16, 16), target_entropy=-15.0, residual_scale=0.1)
    bound = 0.1 * np.ones(15)
    residual = SAC(4, -bound, bound, config, CPU, residual=True)
    assert math.isclose(residual.target_entropy, -15.0 + 15 * math.log(0.1), rel_tol=1e-9)
    assert SAC(4, -bound, bound, config, CPU).target_entropy == -15.0  # not a residual actor


def test_critics_stay_trainable_and_targets_frozen_after_an_update() -> None:
    agent = small_agent()
    agent.update(random_batch())
    assert all(p.requires_grad for p in agent.critic.parameters())
    assert not any(p.requires_grad for p in agent.critic_target.parameters())


def test_bf16_update_is_finite() -> None:
    agent = small_agent(bf16=True)
    losses = agent.update(random_batch())
    assert all(torch.isfinite(v) for v in losses.values())
    assert agent.act(np.zeros(4, np.float32)).dtype == np.float32


def test_deterministic_act_is_the_squashed_mean() -> None:
    agent = small_agent()
    obs = np.linspace(-1, 1, 4).astype(np.float32)
    a1, a2 = agent.act(obs, deterministic=True), agent.act(obs, deterministic=True)
    np.testing.assert_array_equal(a1, a2)
    assert not np.array_equal(agent.act(obs), agent.act(obs))


def test_actor_learning_rate_scales_the_actor_step_alone() -> None:
    """Adam's first step moves each parameter by about its learning rate: the actor's by
    ``actor_learning_rate``, the critics' by ``learning_rate`` as before."""
    moved = {}
    for actor_lr in (None, 1e-5):
        torch.manual_seed(0)
        agent = small_agent(actor_learning_rate=actor_lr)
        before = [p.clone() for p in (*agent.actor.parameters(), *agent.critic.parameters())]
        agent.update(random_batch())
        after = [*agent.actor.parameters(), *agent.critic.parameters()]
        n = len(list(agent.actor.parameters()))
        steps = [(a - b).abs().max().item() for a, b in zip(after, before, strict=True)]
        moved[actor_lr] = (max(steps[:n]), after[n:])
    assert moved[None][0] == pytest.approx(3e-4, rel=0.05)
    assert moved[1e-5][0] == pytest.approx(1e-5, rel=0.05)
    for a, b in zip(moved[None][1], moved[1e-5][1], strict=True):
        torch.testing.assert_close(a, b, rtol=0, atol=0)


def test_residual_penalty_acts_on_residual_actors_alone() -> None:
    """The penalty pulls a residual actor's mean towards zero; an ordinary actor ignores it."""
    steps = {}
    for residual in (False, True):
        for penalty in (0.0, 100.0):
            torch.manual_seed(0)
            config = Config(hidden_sizes=(16, 16), batch_size=8, residual_penalty=penalty)
            agent = SAC(4, -2 * np.ones(2), 2 * np.ones(2), config, CPU, residual=residual)
            agent.update(random_batch())
            steps[residual, penalty] = [p.detach().clone() for p in agent.actor.parameters()]
    for a, b in zip(steps[False, 0.0], steps[False, 100.0], strict=True):
        torch.testing.assert_close(a, b, rtol=0, atol=0)
    assert any(
        not torch.equal(a, b) for a, b in zip(steps[True, 0.0], steps[True, 100.0], strict=True)
    )


def test_residual_penalty_is_per_unit_of_the_residual_bound() -> None:
    """weight * mean|Q| * mean((mu / bound)^2): the same number pulls as hard at any bound."""
    config = Config(hidden_sizes=(16, 16), batch_size=4, residual_penalty=0.5)
    low, high = np.array([-0.1, 0.0]), np.array([0.1, 0.4])  # centres 0 and 0.2, bounds 0.1, 0.2
    total = (-np.ones(2), np.ones(2))
    agent = SAC(4, low, high, config, CPU, total_bounds=total, residual=True)
    mu = torch.tensor([[0.05, 0.1], [0.0, 0.22], [0.1, 0.4], [-0.03, 0.2]])
    q = torch.tensor([2.0, -4.0, 6.0, 0.0])
    loss, grad = agent._behaviour_cloning(random_batch(4), mu, q, q)
    bound = torch.tensor([0.1, 0.2])
    share = (mu - torch.tensor([0.0, 0.2])) / bound
    torch.testing.assert_close(loss, 0.5 * 3.0 * share.square().mean())
    torch.testing.assert_close(grad, 2 * 0.5 * 3.0 * share / bound / mu.numel())


def test_critic_burn_in_trains_the_critics_alone_then_both() -> None:
    from agent_envs import DICT_PENDULUM
    from resprect_agent.core.buffer import ReplayBuffer
    from resprect_agent.core.flatten import ObsFlattener
    from resprect_agent.core.loop import Trainer

    config = Config(hidden_sizes=(32, 32), batch_size=16, train_freq=10, gradient_steps=2)
    env = gym.make(DICT_PENDULUM)
    flatten = ObsFlattener(env.observation_space)
    cpu = torch.device("cpu")
    agent = SAC(flatten.dim, env.action_space.low, env.action_space.high, config, cpu)
    buffer = ReplayBuffer(1000, flatten.dim, 1, cpu)
    trainer = Trainer(agent, env, buffer, flatten, config, critic_burn_in=40)
    trainer.reset(seed=0)
    actor0 = [p.clone() for p in agent.actor.parameters()]
    critic0 = [p.clone() for p in agent.critic.parameters()]
    alpha0 = agent.log_alpha.item()
    trainer.collect(40)  # the burn-in: 4 training iterations of the critics alone

    def same(before, module) -> bool:
        return all(torch.equal(a, b) for a, b in zip(before, module.parameters(), strict=True))

    assert same(actor0, agent.actor) and agent.log_alpha.item() == alpha0
    assert not same(critic0, agent.critic)
    trainer.collect(10)  # then SAC updates
    assert not same(actor0, agent.actor)
    assert agent.log_alpha.item() != alpha0


def test_layer_norm_critics_bound_q_of_inputs_far_outside_the_data() -> None:
    torch.manual_seed(0)
    plain, normed = TwinCritic(6, (16, 16)), TwinCritic(6, (16, 16), layer_norm=True)
    x = torch.randn(32, 6)
    q_plain = [plain(x * s) for s in (1e3, 1e5)]
    q_normed = [normed(x * s) for s in (1e3, 1e5)]
    # a ReLU MLP is nearly linear in the input's scale; LayerNorm divides the scale out
    assert (q_plain[1] - 100 * q_plain[0]).norm() < 0.01 * q_plain[1].norm()
    assert torch.allclose(q_normed[1], q_normed[0], atol=1e-3)
    assert q_normed[1].abs().max() < 10


def test_layer_norm_critics_train_their_norms_by_autograd() -> None:
    agent = small_agent(critic_layer_norm=True)  # backward stays "manual": autograd is implied
    norms = [m for m in agent.critic.modules() if isinstance(m, torch.nn.LayerNorm)]
    assert len(norms) == 4  # two members, two hidden layers each
    before = copy.deepcopy(agent.critic.state_dict())
    losses = agent.update(random_batch())
    assert all(torch.isfinite(v) for v in losses.values())
    after = agent.critic.state_dict()
    changed = [k for k in before if not torch.equal(before[k], after[k])]
    assert set(changed) == set(before)  # every weight, bias and norm parameter moved
