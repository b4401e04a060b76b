"""What every method shares (plain SAC from scratch); each method overrides only what differs."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, ClassVar

import gymnasium as gym
import torch

from resprect_agent.config import Config
from resprect_agent.core.buffer import ReplayBuffer
from resprect_agent.core.checkpoint import Base, BaseActor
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
    base: Base | None = None  # the base policy (a fresh run's: the whole base checkpoint)
    progress: bool = False  # show progress bars of long work before training (--no-progress)


def new_agent(flatten: ObsFlattener, env: gym.Env, ctx: Context, **critic_inputs: Any) -> SAC:
    """A randomly initialised SAC agent for ``env``'s spaces (``td_target_max="task"``: the
    env's ``max_return``)."""
    config = ctx.config
    if config.td_target_max == "task":
        bound = getattr(env.unwrapped, "max_return", None)
        config = dataclasses.replace(config, td_target_max=None if bound is None else float(bound))
    space = env.action_space
    return SAC(flatten.dim, space.low, space.high, config, ctx.device, **critic_inputs)


def require_same_networks(ctx: Context, what: str) -> None:
    """Raise when the base checkpoint's hidden sizes or critic LayerNorm differ from the run's
    config (its networks are loaded into the run's)."""
    assert ctx.base is not None
    base_hidden = ctx.base.hidden_sizes
    if base_hidden != tuple(ctx.config.hidden_sizes):
        sizes = ",".join(map(str, base_hidden))
        raise ConfigError(
            f"{what} needs the base checkpoint's hidden_sizes {base_hidden}, the config has "
            f"{tuple(ctx.config.hidden_sizes)}; add --set hidden_sizes={sizes}"
        )
    base_norm = bool(ctx.base.config.get("critic_layer_norm", False))  # older files: none
    if base_norm != ctx.config.critic_layer_norm:
        raise ConfigError(
            f"{what} loads the base's critics, which have critic_layer_norm={base_norm}, the "
            f"config has {ctx.config.critic_layer_norm}; add --set "
            f"critic_layer_norm={str(base_norm).lower()} or use a base trained with it"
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

    def check_base(self, ctx: Context) -> None:
        """Raise a one-line error when a fresh run's base cannot be loaded into its networks
        (called before the run folder is written; nothing to check here)."""

    def warm_start(self, agent: SAC, flatten: ObsFlattener, env: gym.Env, ctx: Context) -> None:
        """Initialise a fresh run's agent from the base (nothing here; skipped on resume)."""

    def before_training(self, trainer: Trainer, ctx: Context) -> None:
        """Work done once before the first env step of a fresh run (not on resume)."""

    def eval_policy(self, env: gym.Env, ctx: Context) -> tuple[Policy, Callable | None]:
        """(policy, on_reset) of an evaluation-only method."""
        raise NotImplementedError(f"method {self.name} trains; it has no fixed evaluation policy")

    def base_record(self, env: gym.Env, ctx: Context) -> BaseActor | None:
        """The frozen base policy a checkpoint of this method must carry (None: no base)."""
        return None
