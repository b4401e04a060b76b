"""The hand-written backward of the SAC update gives the package's autograd update's gradients
(core.sac_autograd) and trains to the same parameters; FusedAdam steps as torch's Adam."""

from __future__ import annotations

import copy
import dataclasses

import numpy as np
import pytest
import torch
from resprect_agent.config import Config
from resprect_agent.core import checkpoint as ckpt
from resprect_agent.core import dense
from resprect_agent.core.adam import FusedAdam
from resprect_agent.core.buffer import Batch, ReplayBuffer
from resprect_agent.core.demo_mix import DemonstrationMix
from resprect_agent.core.networks import Actor, mlp
from resprect_agent.core.sac import SAC
from resprect_agent.errors import ConfigError

CPU = torch.device("cpu")
CLOSE = {"rtol": 1e-5, "atol": 1e-6}


def grads(params) -> list[torch.Tensor]:
    """Copies of the parameters' gradients, which are then cleared for a reference backward."""
    params = list(params)
    copies = [p.grad.clone() for p in params]
    for p in params:
        p.grad = None
    return copies


@pytest.mark.parametrize("relu_out", [False, True])
def test_dense_backward_matches_autograd(relu_out: bool) -> None:
    torch.manual_seed(0)
    net = mlp(5, (16, 12), 3)
    layers = dense.linears(net)
    x, g = torch.randn(9, 5), torch.randn(9, 3)
    with torch.no_grad():
        out, tape = dense.forward(layers, x, torch.float32, relu_out)
        input_grad = dense.backward(layers, tape, g, relu_out, input_cols=slice(2, None))
    mine = grads(net.parameters())
    x_ref = x.clone().requires_grad_(True)
    ref = net(x_ref)
    ref = torch.relu(ref) if relu_out else ref
    torch.testing.assert_close(out, ref.detach())
    ref.backward(g)
    for a, b in zip(mine, net.parameters(), strict=True):
        torch.testing.assert_close(a, b.grad, **CLOSE)
    torch.testing.assert_close(input_grad, x_ref.grad[:, 2:], **CLOSE)


def test_the_action_share_is_the_distance_from_the_range_centre_in_half_ranges() -> None:
    actor = Actor(4, torch.tensor([0.0, -1.0]), torch.tensor([2.0, 1.0]), (8,))
    assert float(actor.range_share(torch.tensor([[1.0, 0.0]]))) == 0.0
    assert float(actor.range_share(torch.tensor([[2.0, -1.0]]))) == 1.0
    assert float(actor.range_share(torch.tensor([[1.5, 0.0], [1.0, -0.5]]))) == 0.25


def test_actor_backward_matches_autograd() -> None:
    torch.manual_seed(0)
    actor = Actor(4, -2 * torch.ones(3), torch.tensor([2.0, 1.0, 0.5]), (16, 16))
    obs, grad_action, grad_log_prob = torch.randn(7, 4), torch.randn(7, 3), 0.3
    torch.manual_seed(1)
    with torch.no_grad():
        _, _, tape = actor.sample(obs)
        actor.backward(tape, grad_action, grad_log_prob)
    mine = grads(actor.parameters())
    torch.manual_seed(1)
    action, log_prob, _ = actor.sample(obs)
    ((action * grad_action).sum() + grad_log_prob * log_prob.sum()).backward()
    for (name, p), g in zip(actor.named_parameters(), mine, strict=True):
        torch.testing.assert_close(g, p.grad, **CLOSE, msg=name)


def batch_with_base(n: int = 32) -> Batch:
    """Observations whose entry 2 is a base action near the bounds, so the total action clips."""
    g = torch.Generator().manual_seed(4)
    obs, next_obs = torch.randn(n, 5, generator=g), torch.randn(n, 5, generator=g)
    obs[:, 2] = torch.linspace(-0.99, 0.99, n)
    return Batch(
        obs,
        torch.rand(n, 1, generator=g) * 2 - 1,
        torch.randn(n, generator=g),
        next_obs,
        (torch.rand(n, generator=g) < 0.3).float(),
    )


@pytest.mark.parametrize(
    "critic_input",
    [
        "plain",
        "total_action",
        "total_action_penalised",
        "behaviour_cloning",
        "behaviour_cloning_unfiltered",
    ],
)
def test_manual_update_gradients_match_the_autograd_update(critic_input: str) -> None:
    torch.manual_seed(0)
    index = {}
    if critic_input.startswith("total_action"):  # RESPRECT: critics see obs without entry 2
        index = {"critic_obs_index": np.array([0, 1, 3, 4]), "base_index": np.array([2])}
    bc_weight = 0.4 if critic_input.startswith("behaviour_cloning") else 0.0
    q_filter = critic_input != "behaviour_cloning_unfiltered"
    penalty = 0.3 if critic_input.endswith("penalised") else 0.0
    config = Config(
        hidden_sizes=(24, 24),
        batch_size=32,
        gamma=0.9,
        bc_weight=bc_weight,
        bc_q_filter=q_filter,
        residual_penalty=penalty,
    )
    bound = 0.25 if penalty else 1.0  # a bounded residual inside the total action's range
    agent = SAC(
        5, -bound * np.ones(1), bound * np.ones(1), config, CPU, **index,
        total_bounds=(-np.ones(1), np.ones(1)), residual=bool(penalty),
    )  # fmt: skip
    reference, original = copy.deepcopy(agent), copy.deepcopy(agent)
    reference.config = dataclasses.replace(config, backward="autograd")
    batch = batch_with_base()
    if bc_weight:  # the first 16 rows are demonstrations
        batch = batch._replace(demos=16)
    torch.manual_seed(7)
    losses = agent.update(batch)
    torch.manual_seed(7)
    reference_losses = reference.update(batch)
    assert losses.keys() == reference_losses.keys()
    for key, value in losses.items():
        torch.testing.assert_close(value, reference_losses[key], **CLOSE, msg=key)
    for part in ("critic", "actor"):
        for (name, p), r in zip(
            getattr(agent, part).named_parameters(),
            getattr(reference, part).parameters(),
            strict=True,
        ):
            torch.testing.assert_close(p.grad, r.grad, **CLOSE, msg=f"{part}.{name}")
    torch.testing.assert_close(agent.log_alpha.grad, reference.log_alpha.grad, **CLOSE)

    if bc_weight and q_filter:  # the Q filter keeps some demonstration rows and drops others
        torch.manual_seed(7)
        assert copy.deepcopy(original).update(batch)["bc_loss"] > 0
        torch.manual_seed(7)
        action = original.actor.sample(torch.cat([batch.next_obs, batch.obs]))[0][32:48]
        q_data = original.critic.q(original.critic_inputs(batch.obs, batch.actions))[0]
        q_pi = reference.critic.q(reference.critic_inputs(batch.obs[:16], action))[0]
        kept = int((q_data.min(0).values[:16] > q_pi.min(0).values).sum())
        assert 0 < kept < 16, kept

    if penalty:  # the penalty: the mean squared residual per unit of its bound, times its weight
        assert losses["bc_loss"] > 0
    if critic_input == "total_action":  # the actions of the actor loss: some totals clip
        torch.manual_seed(7)
        both = original.actor.sample(torch.cat([batch.next_obs, batch.obs]))[0]
        total = batch.obs[:, 2:3] + both[len(batch.obs) :]
        assert 0 < int((total.abs() > 1).sum()) < len(total)


def filled_demo_mix(obs_dim: int, n: int = 64) -> DemonstrationMix:
    """Random online transitions and demonstrations, half of each batch from the latter."""
    rng = np.random.default_rng(0)
    online, demos = ReplayBuffer(n, obs_dim, 1, CPU), ReplayBuffer(n, obs_dim, 1, CPU)
    for buffer in (online, demos):
        obs = rng.normal(size=(n + 1, obs_dim)).astype(np.float32)
        for i in range(n):
            buffer.add(obs[i], rng.uniform(-1, 1, 1), rng.normal(), obs[i + 1], i % 9 == 8)
    return DemonstrationMix(online, demos, 0.5)


def test_either_backward_trains_to_the_same_parameters_and_resumes_the_other() -> None:
    config = Config(hidden_sizes=(24, 24), batch_size=32, bc_weight=0.4)
    index = {"critic_obs_index": np.array([0, 1, 3, 4]), "base_index": np.array([2])}
    agents = {}
    for backward in ("manual", "autograd"):
        torch.manual_seed(0)
        config = dataclasses.replace(config, backward=backward)
        agents[backward] = SAC(5, -np.ones(1), np.ones(1), config, CPU, **index)
    buffer = filled_demo_mix(5)

    def train_and_compare(manual: SAC, autograd: SAC, steps: int) -> None:
        losses = []
        for agent in (manual, autograd):
            torch.manual_seed(3)
            losses.append(agent.train(buffer, steps))
        assert losses[0]["bc_loss"] > 0  # the demonstration rows' term is in the actor loss
        for key, value in losses[0].items():
            torch.testing.assert_close(value, losses[1][key], **CLOSE, msg=key)
        for part in ("actor", "critic", "critic_target"):
            for (name, p), q in zip(
                getattr(manual, part).named_parameters(),
                getattr(autograd, part).parameters(),
                strict=True,
            ):
                torch.testing.assert_close(p, q, rtol=1e-5, atol=1e-6, msg=f"{part}.{name}")
        torch.testing.assert_close(manual.log_alpha, autograd.log_alpha, rtol=1e-5, atol=1e-6)

    train_and_compare(agents["manual"], agents["autograd"], 5)
    # a manual run's checkpointed state resumes under autograd (the same tensors either way)
    resumed = SAC(5, -np.ones(1), np.ones(1), agents["autograd"].config, CPU, **index)
    # deep-copied as a saved file would be: loading shares Adam's state tensors otherwise
    spaces = ckpt.Spaces(obs={"": [5]}, action_low=[-1.0], action_high=[1.0])
    run = ckpt.Run(method="sac", config={}, env_spec={}, spaces=spaces, base=None)
    checkpoint = copy.deepcopy(ckpt.Checkpoint.of(run, agents["manual"], None, {}, 0.0, None))
    checkpoint.load_agent(resumed)
    train_and_compare(agents["manual"], resumed, 5)
    assert resumed.updates == agents["manual"].updates == 10


def test_an_unknown_backward_is_a_one_line_error() -> None:
    with pytest.raises(ConfigError, match="'backward' in Config: 'jax' is not allowed; use one of"):
        Config(hidden_sizes=(8,), backward="jax")  # before any SAC is made


@pytest.mark.parametrize("unhooked", [False, True])
def test_fused_adam_steps_like_torch_adam_and_after_reloading(unhooked: bool) -> None:
    torch.manual_seed(0)
    a, b = torch.nn.Linear(6, 4), torch.nn.Linear(6, 4)
    b.load_state_dict(a.state_dict())
    mine, theirs = FusedAdam(a.parameters(), lr=1e-2), torch.optim.Adam(b.parameters(), lr=1e-2)
    for step in range(6):
        x = torch.randn(5, 6)
        for net, opt in ((a, mine), (b, theirs)):
            opt.zero_grad()
            net(x).square().sum().backward()
            (mine.step_unhooked if unhooked and opt is mine else opt.step)()
        if step == 2:  # a reload replaces the state tensors the fast path holds
            mine.load_state_dict(copy.deepcopy(mine.state_dict()))
        for p, q in zip(a.parameters(), b.parameters(), strict=True):
            torch.testing.assert_close(p, q, rtol=1e-6, atol=1e-7)
    assert mine.state_dict()["state"][0]["step"] == theirs.state_dict()["state"][0]["step"] == 6


def test_fused_adam_step_unhooked_skips_torch_step_hooks_and_step_keeps_them() -> None:
    net = torch.nn.Linear(3, 2)
    net(torch.ones(1, 3)).sum().backward()
    opt, calls = FusedAdam(net.parameters(), lr=1e-2), []
    opt.register_step_post_hook(lambda *_: calls.append("hook"))
    opt.step()  # the first step is torch's own
    seen = len(calls)
    opt.step_unhooked()
    assert len(calls) == seen
    opt.step()
    assert len(calls) == seen + 1
    assert opt.state_dict()["state"][0]["step"] == 3


@pytest.mark.parametrize("backward", ["manual", "autograd"])
def test_bf16_update_gradients_are_the_float32_ones_to_bf16_precision(backward: str) -> None:
    torch.manual_seed(0)
    config = Config(hidden_sizes=(64, 64), batch_size=32, backward=backward)
    agent = SAC(5, -np.ones(1), np.ones(1), config, CPU)
    bf16 = copy.deepcopy(agent)
    bf16.config = dataclasses.replace(config, bf16=True)
    batch = batch_with_base()
    for a in (agent, bf16):
        torch.manual_seed(7)
        a.update(batch)
    for (name, p), q in zip(agent.critic.named_parameters(), bf16.critic.parameters(), strict=True):
        assert q.grad.dtype == torch.float32
        error = (q.grad - p.grad).norm() / p.grad.norm()
        assert error < 0.05, f"critic.{name}: relative error {error:.3f}"
    # the actor's loss goes through the critics just stepped (a little apart): same direction
    flat = [torch.cat([p.grad.flatten() for p in a.actor.parameters()]) for a in (agent, bf16)]
    assert torch.nn.functional.cosine_similarity(*flat, dim=0) > 0.99
