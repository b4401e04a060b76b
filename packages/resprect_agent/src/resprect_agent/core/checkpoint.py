"""What a checkpoint holds (its typed records, the one place that maps its keys), atomic writing,
loading with one-line errors.

A checkpoint file is ``torch.save`` of a plain dict of tensors, lists and numbers (``torch.load``
reads it with ``weights_only``); ``Checkpoint`` (the SAC methods) and ``PPOCheckpoint`` (ppo) are
its two records, both a ``Run`` (what was trained, how, on which spaces): every other module reads
and writes a checkpoint through their attributes. A run keeps two checkpoints:
``checkpoints/last.pt`` and the one before it, ``checkpoints/previous.pt``, so that a latest file
damaged after it was written (a disk filled, a copy cut short) does not take the run's weights with
it: ``load_resumable`` falls back to it. A SAC method's run also writes ``checkpoints/best.pt``,
the agent at its best evaluation (``Trainer.improves``), without the replay buffer.
"""

from __future__ import annotations

import dataclasses
import os
import random
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from asset_convert.atomic import atomic_file

from resprect_agent.core.buffer import ReplayBuffer
from resprect_agent.core.flatten import ObsFlattener
from resprect_agent.core.sac import SAC
from resprect_agent.errors import CheckpointError

FORMAT = "resprect-checkpoint-1"
PPO_METHOD = "ppo"  # the method whose checkpoints are ``PPOCheckpoint`` records (methods/ppo.py)


def rng_states(env: gym.Env | None) -> dict[str, Any]:
    """The states of every random generator a run draws from."""
    np_state = np.random.get_state(legacy=False)
    states: dict[str, Any] = {
        "python": random.getstate(),
        "numpy": {
            **np_state,
            "state": {**np_state["state"], "key": np_state["state"]["key"].tolist()},
        },
        "torch": torch.get_rng_state(),
        "cuda": torch.cuda.get_rng_state_all() if torch.cuda.is_available() else [],
    }
    if env is not None:
        states["action_space"] = env.action_space.np_random.bit_generator.state
        states["env"] = env.unwrapped.np_random.bit_generator.state
    return states


def set_rng_states(states: dict[str, Any], env: gym.Env | None) -> None:
    """Restore what ``rng_states`` returned."""
    random.setstate(states["python"])
    np_state = states["numpy"]
    key = np.asarray(np_state["state"]["key"], dtype=np.uint32)
    np.random.set_state({**np_state, "state": {**np_state["state"], "key": key}})
    torch.set_rng_state(states["torch"])
    if states["cuda"] and torch.cuda.is_available():
        torch.cuda.set_rng_state_all(states["cuda"])
    if env is not None and "env" in states:
        env.action_space.np_random.bit_generator.state = states["action_space"]
        env.unwrapped.np_random.bit_generator.state = states["env"]


StateDict = dict[str, Any]  # a module's or an optimiser's state_dict()


class _Fields:
    """A checkpoint dict's fields by name; a missing one raises a one-line error naming it."""

    def __init__(self, contents: dict[str, Any], path: Path, prefix: str = "") -> None:
        self.contents, self.path, self.prefix = contents, path, prefix

    def get(self, key: str) -> Any:
        """The value of field ``key``."""
        if key not in self.contents:
            raise CheckpointError(
                f"checkpoint {self.path} lacks the field '{self.prefix}{key}'; "
                "use a complete checkpoint file"
            )
        return self.contents[key]

    def table(self, key: str) -> _Fields:
        """The fields of the dict held in field ``key``."""
        value = self.get(key)
        if not isinstance(value, dict):
            raise CheckpointError(
                f"checkpoint {self.path}: its field '{self.prefix}{key}' is not a dict; "
                "use a complete checkpoint file"
            )
        return _Fields(value, self.path, f"{self.prefix}{key}.")


@dataclass(kw_only=True)
class Spaces:
    """The observation layout and action bounds a checkpoint's networks were built for."""

    obs: dict[str, list[int]]  # key -> shape ("": a Box observation)
    action_low: list[float]
    action_high: list[float]

    @classmethod
    def of(cls, flatten: ObsFlattener, action_space: gym.spaces.Box) -> Spaces:
        """The spaces of an env: its observation flattener's layout, its action bounds."""
        return cls(
            obs=flatten.describe(),
            action_low=action_space.low.tolist(),
            action_high=action_space.high.tolist(),
        )

    def to_dict(self) -> dict[str, Any]:
        """The plain dict a file holds."""
        return {"obs": self.obs, "action_low": self.action_low, "action_high": self.action_high}

    @classmethod
    def from_fields(cls, f: _Fields) -> Spaces:
        """Read back what ``to_dict`` wrote."""
        return cls(
            obs=f.get("obs"), action_low=f.get("action_low"), action_high=f.get("action_high")
        )


@dataclass(kw_only=True, eq=False)  # tensors: no field-wise ==
class BaseActor:
    """A frozen base policy as a residual run's checkpoint keeps it (so that the checkpoint is
    evaluable on its own): the base's actor, config and spaces."""

    actor: StateDict
    config: dict[str, Any]  # the base run's ``config.to_dict``
    spaces: Spaces

    @property
    def hidden_sizes(self) -> tuple[int, ...]:
        """The hidden layer widths of the base's networks."""
        return tuple(self.config["hidden_sizes"])

    def to_dict(self) -> dict[str, Any]:
        """The plain dict a file holds."""
        return {"actor": self.actor, "config": self.config, "spaces": self.spaces.to_dict()}

    @classmethod
    def from_fields(cls, f: _Fields) -> BaseActor:
        """Read back what ``to_dict`` wrote."""
        spaces = Spaces.from_fields(f.table("spaces"))
        return cls(actor=f.get("actor"), config=f.get("config"), spaces=spaces)


@dataclass(kw_only=True, eq=False)  # tensors: no field-wise ==
class Run:
    """What every checkpoint records: the method, its config, the env, its spaces, the base."""

    method: str
    config: dict[str, Any]  # ``config.to_dict``
    env_spec: dict[str, Any]  # ``EnvSpec.to_dict``
    spaces: Spaces
    base: BaseActor | None  # the residual methods' frozen base policy

    @property
    def hidden_sizes(self) -> tuple[int, ...]:
        """The hidden layer widths of the run's networks."""
        return tuple(self.config["hidden_sizes"])

    def to_dict(self) -> dict[str, Any]:
        """The plain dict a file holds (a subclass adds its own fields)."""
        return {
            "format": FORMAT,
            "method": self.method,
            "config": self.config,
            "env_spec": self.env_spec,
            "spaces": self.spaces.to_dict(),
            "base": None if self.base is None else self.base.to_dict(),
        }

    @staticmethod
    def kwargs_from(f: _Fields) -> dict[str, Any]:
        """The ``Run`` fields of a file, as keyword arguments of a record's constructor."""
        base = f.get("base")
        return {
            "method": f.get("method"),
            "config": f.get("config"),
            "env_spec": f.get("env_spec"),
            "spaces": Spaces.from_fields(f.table("spaces")),
            "base": None if base is None else BaseActor.from_fields(f.table("base")),
        }

    def kwargs(self) -> dict[str, Any]:
        """This record's ``Run`` fields, as keyword arguments of a record's constructor."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(Run)}

    def save(self, path: Path, previous: Path | None = None) -> None:
        """Write a temporary file in the same folder, then rename: never a partial file at
        ``path``.

        With ``previous``, the file at ``path`` becomes ``previous`` once the new one is complete
        on disk (renames only: no copy of a buffer-sized file); a run killed between the two
        renames leaves ``previous`` and no ``path``, which ``load_resumable`` handles.
        """
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        with atomic_file(path) as f:  # `.last.pt.<hex>.tmp`, `.best.pt...`: train.py's stale glob
            torch.save(self.to_dict(), f)
            f.flush()
            os.fsync(f.fileno())  # here: the helper's fsync=True would come after the rotation
            if previous is not None and path.exists():
                os.replace(path, previous)


AGENT_PARTS = (
    "actor",
    "critic",
    "critic_target",
    "actor_optimizer",
    "critic_optimizer",
    "log_alpha",
    "alpha_optimizer",
    "updates",
)  # the ``SAC`` attributes a ``Checkpoint`` holds, under the same names
TRAINED_PARTS = tuple(p for p in AGENT_PARTS if p != "updates")  # finetune's warm start
CRITIC_PARTS = ("critic", "critic_target", "critic_optimizer")  # resprect's warm start


@dataclass(kw_only=True, eq=False)  # tensors: no field-wise ==
class Checkpoint(Run):
    """A SAC method's checkpoint: everything needed to resume the run exactly."""

    actor: StateDict
    critic: StateDict
    critic_target: StateDict
    actor_optimizer: StateDict
    critic_optimizer: StateDict
    log_alpha: torch.Tensor
    alpha_optimizer: StateDict
    updates: int
    trainer: dict[str, Any]  # ``Trainer.state_dict``: step, episodes, recent outcomes
    wall_time: float  # seconds of training so far
    rng: dict[str, Any]  # ``rng_states``
    buffer: dict[str, Any] | None  # the replay buffer's ``state_dict``; None: left out

    @classmethod
    def of(
        cls,
        run: Run,
        agent: SAC,
        buffer: ReplayBuffer | None,
        trainer: dict[str, Any],
        wall_time: float,
        env: gym.Env | None,
    ) -> Checkpoint:
        """The checkpoint of a run as it stands; ``buffer=None`` leaves the replay buffer out."""
        return cls(
            **run.kwargs(),
            actor=agent.actor.state_dict(),
            critic=agent.critic.state_dict(),
            critic_target=agent.critic_target.state_dict(),
            actor_optimizer=agent.actor_optimizer.state_dict(),
            critic_optimizer=agent.critic_optimizer.state_dict(),
            log_alpha=agent.log_alpha.detach().cpu(),
            alpha_optimizer=agent.alpha_optimizer.state_dict(),
            updates=agent.updates,
            trainer=trainer,
            wall_time=wall_time,
            rng=rng_states(env),
            buffer=None if buffer is None else buffer.state_dict(),
        )

    @property
    def step(self) -> int:
        """The env steps the run had taken."""
        return self.trainer["step"]

    def load_agent(self, agent: SAC, parts: tuple[str, ...] = AGENT_PARTS) -> None:
        """Copy the named parts (networks, optimisers, ``log_alpha``, ``updates``) to ``agent``."""
        for part in parts:
            value = getattr(self, part)
            if part == "log_alpha":
                with torch.no_grad():
                    agent.log_alpha.copy_(value)
            elif part == "updates":
                agent.updates = value
            else:
                getattr(agent, part).load_state_dict(value)

    def to_dict(self) -> dict[str, Any]:
        """The plain dict a file holds."""
        return {
            **super().to_dict(),
            **{part: getattr(self, part) for part in AGENT_PARTS},
            "progress": {"trainer": self.trainer, "wall_time": self.wall_time},
            "rng": self.rng,
            "buffer": self.buffer,
        }

    @classmethod
    def from_fields(cls, f: _Fields) -> Checkpoint:
        """Read back what ``to_dict`` wrote."""
        progress = f.table("progress")
        return cls(
            **Run.kwargs_from(f),
            **{part: f.get(part) for part in AGENT_PARTS},
            trainer=progress.get("trainer"),
            wall_time=progress.get("wall_time"),
            rng=f.get("rng"),
            buffer=f.get("buffer"),
        )

    @classmethod
    def load(cls, path: Path) -> Checkpoint:
        """A SAC method's checkpoint file (or a run folder's last one): ``load_checkpoint``, and a
        one-line error for a ppo checkpoint (rsl_rl's networks, no SAC actor)."""
        record = load_checkpoint(path)
        if not isinstance(record, Checkpoint):
            raise CheckpointError(
                f"checkpoint {path} is a {record.method} run's, without a SAC actor; "
                "give a checkpoint of a SAC method"
            )
        return record


@dataclass(kw_only=True, eq=False)  # tensors: no field-wise ==
class PPOCheckpoint(Run):
    """The ppo method's checkpoint: rsl_rl's algorithm state, the counters, the generators."""

    ppo: dict[str, Any]  # rsl_rl's ``alg.save()``: networks, optimiser, normaliser, learning rate
    step: int
    episodes: int
    recent: list[list[Any]]  # ``RslVecEnv.recent``'s episode ends, as lists
    wall_time: float
    rng: dict[str, Any]  # ``rng_states(None)``: the vector env is reseeded on resume

    def to_dict(self) -> dict[str, Any]:
        """The plain dict a file holds."""
        progress = {
            "step": self.step,
            "episodes": self.episodes,
            "recent": self.recent,
            "wall_time": self.wall_time,
        }
        return {**super().to_dict(), "ppo": self.ppo, "progress": progress, "rng": self.rng}

    @classmethod
    def from_fields(cls, f: _Fields) -> PPOCheckpoint:
        """Read back what ``to_dict`` wrote."""
        progress = f.table("progress")
        return cls(
            **Run.kwargs_from(f),
            ppo=f.get("ppo"),
            step=progress.get("step"),
            episodes=progress.get("episodes"),
            recent=progress.get("recent"),
            wall_time=progress.get("wall_time"),
            rng=f.get("rng"),
        )


Base = BaseActor | Checkpoint  # a base policy: a --base checkpoint, or what a run kept of it


LAST = Path("checkpoints") / "last.pt"  # a run folder's checkpoint
PREVIOUS = Path("checkpoints") / "previous.pt"  # the one before it (Run.save's previous)
BEST = Path("checkpoints") / "best.pt"  # the policy of its best evaluation (no replay buffer)


def load_checkpoint(path: Path) -> Checkpoint | PPOCheckpoint:
    """The record of a checkpoint file (or of a run folder's last one); a missing, corrupt or
    foreign file, or one without a field its record needs, raises a one-line error."""
    path = Path(path)
    if path.is_dir():  # a run folder stands for its last checkpoint
        if not (path / LAST).is_file():
            raise CheckpointError(f"{path} is a folder without {LAST}; give a checkpoint file")
        path = path / LAST
    if not path.is_file():
        raise CheckpointError(f"checkpoint {path} does not exist")
    try:
        contents = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as err:  # torch raises many types for truncated or corrupt files
        raise CheckpointError(
            f"checkpoint {path} is corrupt or truncated ({type(err).__name__}); "
            "use a complete checkpoint file"
        ) from None
    if not isinstance(contents, dict) or contents.get("format") != FORMAT:
        raise CheckpointError(f"checkpoint {path} is not a {FORMAT} file")
    record = PPOCheckpoint if contents.get("method") == PPO_METHOD else Checkpoint
    return record.from_fields(_Fields(contents, path))


def load_resumable(run: Path) -> tuple[Checkpoint | PPOCheckpoint, str | None]:
    """The record of a run folder's latest readable checkpoint, and a one-line note when it is
    ``PREVIOUS`` because ``LAST`` is missing or unreadable (None when ``LAST`` was read).

    After a fallback the previous checkpoint is renamed to ``LAST``: the unreadable file is
    dropped, and the next save keeps this one as the previous again (instead of the damaged one).
    """
    last, previous = run / LAST, run / PREVIOUS
    try:
        return load_checkpoint(last), None
    except CheckpointError as err:
        if not previous.is_file():
            raise
        latest = str(err).partition(";")[0]  # what is wrong with it, less the advice
    try:
        record = load_checkpoint(previous)
    except CheckpointError as err:
        raise CheckpointError(f"{latest}; {str(err).partition(';')[0]}") from None
    os.replace(previous, last)
    note = f"resuming from {previous.name}, the checkpoint before it (renamed {last.name})"
    return record, f"warning: {latest}; {note}"
