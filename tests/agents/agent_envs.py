"""Small offline envs and fixtures for the agent tests: a Dict-observation Pendulum, tiny runs."""

from __future__ import annotations

from pathlib import Path
from typing import ClassVar

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.envs.classic_control.pendulum import PendulumEnv
from resprect_agent.train import main

DICT_PENDULUM = "agent_envs:DictPendulum-v0"
TINY = [
    "--preset", "cpu", "--no-progress", "--device", "cpu",
    "--set", "hidden_sizes=32,32", "--set", "batch_size=32", "--set", "buffer_size=5000",
    "--set", "eval_episodes=1", "--set", "eval_only_episodes=2", "--set", "torch_threads=1",
    "--set", "train_freq=5", "--set", "gradient_steps=2",
]  # fmt: skip


class DictPendulum(gym.Env):
    """Pendulum-v1 with a Dict observation (``angle``: cos, sin; ``velocity``), actions in [-1, 1].

    ``obj`` picks the pendulum's mass (``light`` 0.5, ``heavy`` 2, default 1), so that
    multi-object methods have objects; ``info["is_success"]``: the pendulum is upright.
    """

    metadata: ClassVar[dict] = {"render_modes": []}

    MASSES: ClassVar[dict[str, float]] = {"light": 0.5, "default": 1.0, "heavy": 2.0}

    def __init__(self, obj: str = "default") -> None:
        self.inner = PendulumEnv()
        self.inner.m = self.MASSES[obj]
        self.observation_space = gym.spaces.Dict(
            {
                "angle": gym.spaces.Box(-1.0, 1.0, (2,), np.float32),
                "velocity": gym.spaces.Box(-8.0, 8.0, (1,), np.float32),
            }
        )
        self.action_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)

    def _dict(self, obs: np.ndarray) -> dict[str, np.ndarray]:
        return {"angle": obs[:2].astype(np.float32), "velocity": obs[2:].astype(np.float32)}

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        obs, info = self.inner.reset(seed=int(self.np_random.integers(2**31)))
        return self._dict(obs), {**info, "is_success": False}

    def step(self, action: np.ndarray):
        obs, reward, terminated, truncated, _ = self.inner.step(2.0 * np.asarray(action))
        return self._dict(obs), reward, terminated, truncated, {"is_success": bool(obs[0] > 0.95)}


gym.register("DictPendulum-v0", entry_point=DictPendulum, max_episode_steps=100)


def train_run(
    out: Path, method: str, *extra: str, env: str = DICT_PENDULUM, steps: int = 200
) -> int:
    """Run the training CLI in-process with the tiny settings; its exit status."""
    args = ["--method", method, "--env", env, "--out", str(out), "--total-timesteps", str(steps)]
    return main([*args, *TINY, "--set", f"eval_every={steps}", *extra])


@pytest.fixture(scope="session")
def base_checkpoint(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A short SAC run on DictPendulum: the base policy of the residual methods' tests."""
    out = tmp_path_factory.mktemp("base")
    assert train_run(out, "sac", steps=300) == 0
    return out / "checkpoints" / "last.pt"
