"""What every method shares (plain SAC from scratch); each method overrides only what differs."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, ClassVar

import gymnasium as gym
import torch

from resprect_agent.config import Config
from resprect_agent.core.buffer import ReplayBuffer
from resprect_agent.core.evaluate import Policy
from resprect_agent.core.flatten import ObsFlattener
from resprect_agent.core.loop import Trainer
from resprect_agent.core.sac import SAC
from resprect_agent.errors import ConfigError


@dataclass
class Context:
    """What a method may use to build its env and agent."""

    config: Config
    device: torch.device
    seed: int
    make_env: Callable[[str | None], gym.Env]  # object name (None: the run's --obj) -> a new env
    base: dict[str, Any] | None = None  # the base checkpoint's contents, for methods that need one
    progress: bool = False  # show progress bars of long work before training (--no-progress)


def new_agent(flatten: ObsFlattener, env: gym.Env, ctx: Context, **critic_inputs: Any) -> SAC:
    """A randomly initialised SAC agent for ``env``'s spaces."""
    space = env.action_space
    return SAC(flatten.dim, space.low, space.high, ctx.config, ctx.device, **critic_inputs)


def require_same_networks(ctx: Context, what: str) -> None:
    """Raise when the base checkpoint's hidden sizes differ from the run's config."""
    assert ctx.base is not None
    base_hidden = tuple(ctx.base["config"]["hidden_sizes"])
    if base_hidden != tuple(ctx.config.hidden_sizes):
        sizes = ",".join(map(str, base_hidden))
        raise ConfigError(
            f"{what} needs the base checkpoint's hidden_sizes {base_hidden}, the config has "
            f"{tuple(ctx.config.hidden_sizes)}; add --set hidden_sizes={sizes}"
        )


class Method:
    """SAC from scratch: the env as it is, a random agent, an empty buffer."""

    name: ClassVar[str] = "sac"
    needs_base: ClassVar[bool] = False
    trains: ClassVar[bool] = True

    def check_installed(self) -> None:
        """Raise a one-line error when a package the method needs is missing (an extra)."""

    def wrap_env(self, env: gym.Env, ctx: Context) -> gym.Env:
        """The env the agent acts in."""
        return env

    def make_agent(self, flatten: ObsFlattener, env: gym.Env, ctx: Context) -> SAC:
        """The agent's networks and inputs, randomly initialised."""
        return new_agent(flatten, env, ctx)

    def make_buffer(self, ctx: Context, obs_dim: int, act_dim: int) -> ReplayBuffer:
        """The empty replay buffer of a run."""
        return ReplayBuffer(ctx.config.buffer_size, obs_dim, act_dim, ctx.device)

    def warm_start(self, agent: SAC, flatten: ObsFlattener, env: gym.Env, ctx: Context) -> None:
        """Initialise a fresh run's agent from the base (nothing here; skipped on resume)."""

    def before_training(self, trainer: Trainer, ctx: Context) -> None:
        """Work done once before the first env step of a fresh run (not on resume)."""

    def eval_policy(self, env: gym.Env, ctx: Context) -> tuple[Policy, Callable | None]:
        """(policy, on_reset) of an evaluation-only method."""
        raise NotImplementedError(f"method {self.name} trains; it has no fixed evaluation policy")

    def base_record(self, env: gym.Env, ctx: Context) -> dict[str, Any] | None:
        """The frozen base policy a checkpoint of this method must carry (None: no base)."""
        return None
