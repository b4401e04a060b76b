"""Gymnasium registration of the env ids, from one table of (id, entry point, kwargs, max steps)."""

from __future__ import annotations

import gymnasium as gym

ENV_TABLE: tuple[tuple[str, str, dict, int], ...] = (
    ("ICubGrasp-v0", "icub_grasp_env.envs.grasp_env:ICubGraspEnv", {}, 2000),
)


def register_all() -> None:
    """Register every id of ENV_TABLE once (importing the package twice is harmless)."""
    for env_id, entry_point, kwargs, max_steps in ENV_TABLE:
        if env_id not in gym.registry:
            gym.register(
                id=env_id, entry_point=entry_point, kwargs=kwargs, max_episode_steps=max_steps
            )
