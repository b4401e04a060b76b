"""Seeded evaluation episodes of any policy: success rate, mean return, mean length, and how the
episodes ended."""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np

Policy = Callable[[Any], np.ndarray]

TIME_LIMIT = "time_limit"  # truncated: the step limit ended the episode
TERMINATED = "terminated"  # terminated by an env that names no `info["termination"]`


def episode_end(terminated: bool, info: dict[str, Any]) -> str:
    """How an episode ended: the env's `info["termination"]` (ICubGrasp-v0's "success",
    "object_moved", ...), else TERMINATED, or TIME_LIMIT when it was truncated."""
    if not terminated:
        return TIME_LIMIT
    return str(info.get("termination") or TERMINATED)


def end_shares(ends: Iterable[str]) -> dict[str, float]:
    """The share of each episode end among `ends` (empty: none)."""
    counts = Counter(ends)
    total = sum(counts.values())
    return {end: n / total for end, n in sorted(counts.items())}


@dataclass(frozen=True)
class EvalResult:
    """Aggregates of a set of evaluation episodes."""

    success_rate: float
    mean_return: float
    mean_length: float
    returns: tuple[float, ...]
    ends: dict[str, float] = field(default_factory=dict)  # episode end -> share (episode_end)


def run_episode(env: gym.Env, policy: Policy, seed: int, on_reset: Callable | None = None):
    """(return, length, success, end) of one episode from ``env.reset(seed=seed)``."""
    obs, info = env.reset(seed=seed)
    if on_reset is not None:
        on_reset(env)
    total, length, done, terminated = 0.0, 0, False, False
    while not done:
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        total += float(reward)
        length += 1
        done = terminated or truncated
    return total, length, bool(info.get("is_success", False)), episode_end(terminated, info)


def evaluate(
    env: gym.Env, policy: Policy, episodes: int, seed: int, on_reset: Callable | None = None
) -> EvalResult:
    """Episodes with seeds ``seed, seed+1, ...``; ``on_reset(env)`` runs after each reset."""
    runs = [run_episode(env, policy, seed + i, on_reset) for i in range(episodes)]
    returns = tuple(run[0] for run in runs)
    return EvalResult(
        success_rate=float(np.mean([run[2] for run in runs])),
        mean_return=float(np.mean(returns)),
        mean_length=float(np.mean([run[1] for run in runs])),
        returns=returns,
        ends=end_shares(run[3] for run in runs),
    )
