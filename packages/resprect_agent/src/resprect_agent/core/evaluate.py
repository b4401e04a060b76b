"""Seeded evaluation episodes of any policy: success rate, mean return, mean length."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np

Policy = Callable[[Any], np.ndarray]


@dataclass(frozen=True)
class EvalResult:
    """Aggregates of a set of evaluation episodes."""

    success_rate: float
    mean_return: float
    mean_length: float
    returns: tuple[float, ...]


def run_episode(env: gym.Env, policy: Policy, seed: int, on_reset: Callable | None = None):
    """(return, length, success) of one episode from ``env.reset(seed=seed)``."""
    obs, info = env.reset(seed=seed)
    if on_reset is not None:
        on_reset(env)
    total, length, done = 0.0, 0, False
    while not done:
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        total += float(reward)
        length += 1
        done = terminated or truncated
    return total, length, bool(info.get("is_success", False))


def evaluate(
    env: gym.Env, policy: Policy, episodes: int, seed: int, on_reset: Callable | None = None
) -> EvalResult:
    """Episodes with seeds ``seed, seed+1, ...``; ``on_reset(env)`` runs after each reset."""
    runs = [run_episode(env, policy, seed + i, on_reset) for i in range(episodes)]
    returns = tuple(r for r, _, _ in runs)
    return EvalResult(
        success_rate=float(np.mean([s for _, _, s in runs])),
        mean_return=float(np.mean(returns)),
        mean_length=float(np.mean([n for _, n, _ in runs])),
        returns=returns,
    )
