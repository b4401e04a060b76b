"""Flare: exact vectors on hand-made features, and the wrappers on a fake pixel env."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, SyncVectorEnv
from resprect_agent.errors import EnvSetupError
from resprect_agent.features import (
    FlareHistory,
    FlareObservation,
    FlareVectorObservation,
    make_encoder,
)

F0, F1, F2 = np.array([1.0, 2.0]), np.array([3.0, 5.0]), np.array([4.0, 9.0])
ZERO = np.zeros(2)


def test_flare_at_reset_and_after_one_and_two_steps() -> None:
    history = FlareHistory(num_envs=1, feature_dim=2)
    at_reset = history.push(F0[None], restart=True)[0]
    np.testing.assert_array_equal(at_reset, np.concatenate([F0, ZERO, F0, ZERO, F0]))
    after_one = history.push(F1[None], restart=False)[0]
    np.testing.assert_array_equal(after_one, [1, 2, 0, 0, 1, 2, -2, -3, 3, 5])
    after_two = history.push(F2[None], restart=False)[0]
    np.testing.assert_array_equal(after_two, [1, 2, -2, -3, 3, 5, -1, -4, 4, 9])
    assert after_two.dtype == np.float32


def test_reset_in_the_middle_of_a_vector_env_restarts_only_that_env() -> None:
    history = FlareHistory(num_envs=3, feature_dim=2)
    history.push(np.stack([F0, F0 + 10, F0 + 20]), restart=True)
    history.push(np.stack([F1, F1 + 10, F1 + 20]), restart=False)
    flare = history.push(np.stack([F2, F2 + 10, F2 + 20]), restart=np.array([False, True, False]))
    np.testing.assert_array_equal(flare[0], [1, 2, -2, -3, 3, 5, -1, -4, 4, 9])
    np.testing.assert_array_equal(flare[1], np.concatenate([F2 + 10, ZERO, F2 + 10, ZERO, F2 + 10]))
    np.testing.assert_array_equal(flare[2], flare[0] + np.tile([20, 20, 0, 0], 3)[:10])
    after = history.push(np.stack([F0, F0, F0]), restart=False, env_ids=None)
    restarted = F2 + 10
    np.testing.assert_array_equal(
        after[1], np.concatenate([restarted, ZERO, restarted, restarted - F0, F0])
    )


def test_push_of_some_envs_leaves_the_others_alone() -> None:
    history = FlareHistory(num_envs=2, feature_dim=2)
    history.push(np.stack([F0, F1]), restart=True)
    history.push(F2[None], restart=False, env_ids=np.array([1]))
    flare = history.push(np.stack([F1, F2]), restart=False)
    np.testing.assert_array_equal(flare[0], np.concatenate([F0, ZERO, F0, F0 - F1, F1]))
    np.testing.assert_array_equal(flare[1], np.concatenate([F1, F1 - F2, F2, ZERO, F2]))


class FramePixelEnv(gym.Env):
    """Fake pixel env: frame k is filled with k (a global frame counter); stack (t, t-1, t-2)."""

    def __init__(self, episode_steps: int = 100, size: int = 8) -> None:
        self.episode_steps = episode_steps
        self.size = size
        self.observation_space = spaces.Dict(
            {
                "pixels": spaces.Box(0, 255, (3, size, size, 3), np.uint8),
                "joints": spaces.Box(-1.0, 1.0, (9,), np.float64),
            }
        )
        self.action_space = spaces.Box(-1.0, 1.0, (2,), np.float32)
        self._frame_id = 0
        self._stack: list[int] = []
        self._steps = 0

    def _observation(self) -> dict[str, np.ndarray]:
        frames = [np.full((self.size, self.size, 3), k, np.uint8) for k in self._stack]
        return {"pixels": np.stack(frames), "joints": np.full(9, 0.1 * self._steps)}

    def _new_frame(self) -> None:
        self._frame_id += 1
        self._stack = [self._frame_id, *self._stack][:3]

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self._steps = 0
        self._new_frame()
        self._stack = [self._stack[0]] * 3  # no past at reset: the frame repeated
        return self._observation(), {}

    def step(self, action):
        self._steps += 1
        self._new_frame()
        return self._observation(), 0.0, self._steps >= self.episode_steps, False, {}


class FrameIdEncoder:
    """Encoder whose feature of a frame is (k, k^2) for frame k; records every frame it sees."""

    out_dim = 2

    def __init__(self) -> None:
        self.calls: list[list[int]] = []

    def encode(self, frames: np.ndarray) -> torch.Tensor:
        ids = [int(f[0, 0, 0]) for f in frames]
        self.calls.append(ids)
        return torch.tensor([[k, k * k] for k in ids], dtype=torch.float32)


def feature(k: int) -> np.ndarray:
    """FrameIdEncoder's feature of frame k."""
    return np.array([k, k * k], dtype=np.float32)


def expected_flare(k2: int, k1: int, k0: int) -> np.ndarray:
    """Flare of frames k2 = t-2, k1 = t-1, k0 = t."""
    f2, f1, f0 = feature(k2), feature(k1), feature(k0)
    return np.concatenate([f2, f2 - f1, f1, f1 - f0, f0])


def test_flare_observation_encodes_each_frame_once() -> None:
    encoder = FrameIdEncoder()
    env = FlareObservation(FramePixelEnv(episode_steps=2), encoder)
    obs, _ = env.reset(seed=0)
    np.testing.assert_array_equal(obs["flare"], expected_flare(1, 1, 1))
    obs, *_ = env.step(env.action_space.sample())
    np.testing.assert_array_equal(obs["flare"], expected_flare(1, 1, 2))
    obs, _, terminated, *_ = env.step(env.action_space.sample())
    np.testing.assert_array_equal(obs["flare"], expected_flare(1, 2, 3))
    assert terminated
    obs, _ = env.reset()
    np.testing.assert_array_equal(obs["flare"], expected_flare(4, 4, 4))
    assert encoder.calls == [[1], [2], [3], [4]]  # one new frame per call, none twice


def test_flare_observation_spaces_with_the_real_small_encoder() -> None:
    env = FlareObservation(FramePixelEnv(), make_encoder("small"))
    assert set(env.observation_space.spaces) == {"flare", "joints"}
    flare_space = env.observation_space["flare"]
    assert flare_space.shape == (5 * 256,) and flare_space.dtype == np.float32
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    obs, *_ = env.step(env.action_space.sample())
    assert env.observation_space.contains(obs)
    assert not np.array_equal(obs["flare"][768:1024], np.zeros(256))  # d(t) of two frames


def test_env_without_pixels_is_a_clear_error() -> None:
    class StateEnv(FramePixelEnv):
        def __init__(self) -> None:
            super().__init__()
            self.observation_space = spaces.Dict({"joints": spaces.Box(-1, 1, (9,))})

    with pytest.raises(EnvSetupError, match="obs_mode='pixels'"):
        FlareObservation(StateEnv(), FrameIdEncoder())


def vector_env(mode: AutoresetMode, encoder: FrameIdEncoder) -> FlareVectorObservation:
    """Three fake pixel envs; env 1 ends after 2 steps, the others after 100."""
    fns = [lambda n=n: FramePixelEnv(episode_steps=n) for n in (100, 2, 100)]
    return FlareVectorObservation(SyncVectorEnv(fns, autoreset_mode=mode), encoder)


def test_vector_next_step_autoreset_restarts_one_env_in_one_batch() -> None:
    encoder = FrameIdEncoder()
    env = vector_env(AutoresetMode.NEXT_STEP, encoder)
    assert env.single_observation_space["flare"].shape == (10,)
    assert env.observation_space["flare"].shape == (3, 10)
    obs, _ = env.reset(seed=0)
    np.testing.assert_array_equal(obs["flare"][1], expected_flare(1, 1, 1))
    actions = env.action_space.sample()
    env.step(actions)
    obs, _, terminated, *_ = env.step(actions)
    np.testing.assert_array_equal(terminated, [False, True, False])
    np.testing.assert_array_equal(obs["flare"][1], expected_flare(1, 2, 3))
    obs, *_ = env.step(actions)  # env 1 now autoresets: its frame 4 starts a new episode
    np.testing.assert_array_equal(obs["flare"][1], expected_flare(4, 4, 4))
    np.testing.assert_array_equal(obs["flare"][0], expected_flare(2, 3, 4))
    obs, *_ = env.step(actions)
    np.testing.assert_array_equal(obs["flare"][1], expected_flare(4, 4, 5))
    assert encoder.calls == [[1, 1, 1], [2, 2, 2], [3, 3, 3], [4, 4, 4], [5, 5, 5]]
    assert env.observation_space.contains(obs)


def test_vector_same_step_autoreset_converts_the_final_observation() -> None:
    encoder = FrameIdEncoder()
    env = vector_env(AutoresetMode.SAME_STEP, encoder)
    env.reset(seed=0)
    actions = env.action_space.sample()
    env.step(actions)
    obs, _, terminated, _, info = env.step(actions)  # env 1 ends (frame 3), resets (frame 4)
    assert terminated[1] and set(info["final_obs"][1]) == {"flare", "joints"}
    np.testing.assert_array_equal(info["final_obs"][1]["flare"], expected_flare(1, 2, 3))
    np.testing.assert_array_equal(obs["flare"][1], expected_flare(4, 4, 4))
    np.testing.assert_array_equal(obs["flare"][0], expected_flare(1, 2, 3))
    assert encoder.calls[-1] == [3, 4, 3, 3]  # new frames of all envs, then env 1's final frame


def test_vector_reset_mask_restarts_only_the_masked_env() -> None:
    encoder = FrameIdEncoder()
    env = vector_env(AutoresetMode.DISABLED, encoder)
    env.reset(seed=0)
    env.step(env.action_space.sample())
    obs, _ = env.reset(options={"reset_mask": np.array([False, True, False])})
    np.testing.assert_array_equal(obs["flare"][1], expected_flare(3, 3, 3))
    np.testing.assert_array_equal(obs["flare"][0], expected_flare(1, 1, 2))  # kept, not re-encoded
    assert encoder.calls[-1] == [3]
