"""What a checkpoint holds (one function lists it), atomic writing, loading with one-line errors.

A run keeps two checkpoints: ``checkpoints/last.pt`` and the one before it,
``checkpoints/previous.pt``, so that a latest file damaged after it was written (a disk filled,
a copy cut short) does not take the run's weights with it: ``load_resumable`` falls back to it.
"""

from __future__ import annotations

import os
import random
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from asset_convert.atomic import atomic_file

from resprect_agent.core.buffer import ReplayBuffer
from resprect_agent.core.sac import SAC
from resprect_agent.errors import CheckpointError

FORMAT = "resprect-checkpoint-1"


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


def checkpoint_contents(
    agent: SAC,
    buffer: ReplayBuffer | None,
    progress: dict[str, Any],
    env: gym.Env | None,
    meta: dict[str, Any],
) -> dict[str, Any]:
    """Everything needed to resume exactly; ``buffer=None`` leaves the replay buffer out."""
    return {
        "format": FORMAT,
        **meta,  # method, config, observation/action spaces, frozen base policy
        "actor": agent.actor.state_dict(),
        "critic": agent.critic.state_dict(),
        "critic_target": agent.critic_target.state_dict(),
        "actor_optimizer": agent.actor_optimizer.state_dict(),
        "critic_optimizer": agent.critic_optimizer.state_dict(),
        "log_alpha": agent.log_alpha.detach().cpu(),
        "alpha_optimizer": agent.alpha_optimizer.state_dict(),
        "updates": agent.updates,
        "progress": progress,
        "rng": rng_states(env),
        "buffer": None if buffer is None else buffer.state_dict(),
    }


def load_agent_state(agent: SAC, contents: dict[str, Any], parts: tuple[str, ...]) -> None:
    """Copy the named parts (networks, optimisers, ``log_alpha``, ``updates``) into ``agent``."""
    for part in parts:
        if part == "log_alpha":
            with torch.no_grad():
                agent.log_alpha.copy_(contents["log_alpha"])
        elif part == "updates":
            agent.updates = contents["updates"]
        else:
            getattr(agent, part).load_state_dict(contents[part])


AGENT_PARTS = (
    "actor",
    "critic",
    "critic_target",
    "actor_optimizer",
    "critic_optimizer",
    "log_alpha",
    "alpha_optimizer",
    "updates",
)


def save_checkpoint(path: Path, contents: dict[str, Any], previous: Path | None = None) -> None:
    """Write a temporary file in the same folder, then rename: never a partial file at ``path``.

    With ``previous``, the file at ``path`` becomes ``previous`` once the new one is complete on
    disk (renames only: no copy of a buffer-sized file); a run killed between the two renames
    leaves ``previous`` and no ``path``, which ``load_resumable`` handles.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_file(path) as f:  # `.last.pt.<hex>.tmp`: train.py's stale glob
        torch.save(contents, f)
        f.flush()
        os.fsync(f.fileno())  # here: the helper's fsync=True would come after the rotation
        if previous is not None and path.exists():
            os.replace(path, previous)


LAST = Path("checkpoints") / "last.pt"  # a run folder's checkpoint
PREVIOUS = Path("checkpoints") / "previous.pt"  # the one before it (save_checkpoint's previous)


def load_checkpoint(path: Path) -> dict[str, Any]:
    """The contents of a checkpoint file (or of a run folder's last one); a missing, corrupt or
    foreign file raises a one-line error."""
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
    return contents


def load_resumable(run: Path) -> tuple[dict[str, Any], str | None]:
    """The contents of a run folder's latest readable checkpoint, and a one-line note when it is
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
        contents = load_checkpoint(previous)
    except CheckpointError as err:
        raise CheckpointError(f"{latest}; {str(err).partition(';')[0]}") from None
    os.replace(previous, last)
    note = f"resuming from {previous.name}, the checkpoint before it (renamed {last.name})"
    return contents, f"warning: {latest}; {note}"
