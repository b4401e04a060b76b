"""Observation wrappers that replace the camera frames (`pixels`) by the Flare vector (`flare`).

The env in pixel mode returns `pixels` as uint8 (K, H, W, 3), the K most recent head-camera frames
with the newest first (or one frame (H, W, 3)). Only the newest frame is new at each step, so only
it is encoded; Flare's history supplies the older features. The replay buffer then stores a 5 x D
float vector instead of images.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv, VectorWrapper
from gymnasium.vector.utils import batch_space

from resprect_agent.errors import EnvSetupError
from resprect_agent.features.encoders import Encoder
from resprect_agent.features.flare import FlareHistory, flare_dim

PIXELS_KEY = "pixels"
FLARE_KEY = "flare"
NEWEST_FRAME = 0  # index of frame t in the env's frame stack (t, t-1, t-2)
_STACKED_BATCH_NDIM = 5  # (n, K, H, W, 3)


def flare_observation_space(space: gym.Space, feature_dim: int) -> spaces.Dict:
    """The env's Dict observation space with `pixels` replaced by a float32 `flare` Box (5 x D)."""
    pixels = space.spaces.get(PIXELS_KEY) if isinstance(space, spaces.Dict) else None
    if not (
        isinstance(pixels, spaces.Box)
        and pixels.dtype == np.uint8
        and len(pixels.shape) in (3, 4)
        and pixels.shape[-1] == 3
    ):
        raise EnvSetupError(
            f"Flare needs a Dict observation with a uint8 '{PIXELS_KEY}' Box shaped "
            f"([K,] H, W, 3), got {space}; make the env with obs_mode='pixels'"
        )
    kept = {key: sub for key, sub in space.spaces.items() if key != PIXELS_KEY}
    kept[FLARE_KEY] = spaces.Box(-np.inf, np.inf, (flare_dim(feature_dim),), np.float32)
    return spaces.Dict(kept)


def newest_frames(pixels: np.ndarray) -> np.ndarray:
    """Frame t of each env: (n, K, H, W, 3) or (n, H, W, 3) -> (n, H, W, 3)."""
    pixels = np.asarray(pixels)
    return pixels[:, NEWEST_FRAME] if pixels.ndim == _STACKED_BATCH_NDIM else pixels


def encode_features(encoder: Encoder, frames: np.ndarray) -> np.ndarray:
    """Features of a batch of frames as a float32 numpy array (n, D)."""
    return encoder.encode(frames).float().cpu().numpy()


def with_flare(observation: dict[str, Any], flare: np.ndarray) -> dict[str, Any]:
    """A copy of `observation` without `pixels` and with `flare`."""
    out = {key: value for key, value in observation.items() if key != PIXELS_KEY}
    out[FLARE_KEY] = flare
    return out


class FlareObservation(gym.Wrapper):
    """Single env: `pixels` -> `flare`, the encoder run once per step on the newest frame."""

    def __init__(self, env: gym.Env, encoder: Encoder) -> None:
        super().__init__(env)
        self.encoder = encoder
        self.observation_space = flare_observation_space(env.observation_space, encoder.out_dim)
        self._history = FlareHistory(1, encoder.out_dim)

    def reset(self, **kwargs: Any) -> tuple[dict[str, Any], dict[str, Any]]:
        """Reset the env; the flare restarts at [f, 0, f, 0, f]."""
        observation, info = self.env.reset(**kwargs)
        return self._convert(observation, restart=True), info

    def step(self, action: Any) -> tuple[dict[str, Any], Any, bool, bool, dict[str, Any]]:
        """Step the env and encode its newest frame."""
        observation, reward, terminated, truncated, info = self.env.step(action)
        return self._convert(observation, restart=False), reward, terminated, truncated, info

    def _convert(self, observation: dict[str, Any], *, restart: bool) -> dict[str, Any]:
        """Encode frame t and replace `pixels` by the flare vector."""
        frames = newest_frames(np.asarray(observation[PIXELS_KEY])[None])
        flare = self._history.push(encode_features(self.encoder, frames), restart)
        return with_flare(observation, flare[0])


class FlareVectorObservation(VectorWrapper):
    """Vector env: `pixels` -> `flare`, all envs' new frames encoded in one batch per step.

    Follows the env's autoreset mode: next-step (gymnasium's default: the obs after a done step is
    a reset obs), same-step (reset obs at once, `info["final_obs"]` converted too) and disabled
    (envs restarted through `reset(options={"reset_mask": mask})`).
    """

    def __init__(self, env: VectorEnv, encoder: Encoder) -> None:
        super().__init__(env)
        self.encoder = encoder
        self.single_observation_space = flare_observation_space(
            env.single_observation_space, encoder.out_dim
        )
        self.observation_space = batch_space(self.single_observation_space, env.num_envs)
        self._autoreset = AutoresetMode(env.metadata.get("autoreset_mode", AutoresetMode.NEXT_STEP))
        self._history = FlareHistory(env.num_envs, encoder.out_dim)
        self._flare = np.zeros((env.num_envs, flare_dim(encoder.out_dim)), dtype=np.float32)
        self._restart_next = np.zeros(env.num_envs, dtype=bool)

    def reset(
        self, *, seed: int | list[int] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        """Reset all envs (or those of `options["reset_mask"]`); their flares restart."""
        mask = (options or {}).get("reset_mask")
        ids = np.arange(self.num_envs) if mask is None else np.flatnonzero(mask)
        observation, info = self.env.reset(seed=seed, options=options)
        frames = newest_frames(observation[PIXELS_KEY])[ids]
        self._flare[ids] = self._history.push(encode_features(self.encoder, frames), True, ids)
        self._restart_next[ids] = False
        return with_flare(observation, self._flare.copy()), info

    def step(
        self, actions: Any
    ) -> tuple[dict[str, Any], np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """Step all envs, encode the new frames (and same-step final frames) in one batch."""
        observation, reward, terminated, truncated, info = self.env.step(actions)
        done = np.logical_or(terminated, truncated)
        frames = newest_frames(observation[PIXELS_KEY])
        final_ids = self._final_ids(info)
        if final_ids.size:
            final = np.stack([np.asarray(info["final_obs"][i][PIXELS_KEY]) for i in final_ids])
            frames = np.concatenate([frames, newest_frames(final)])
        features = encode_features(self.encoder, frames)
        if final_ids.size:
            final_flare = self._history.push(features[self.num_envs :], False, final_ids)
            info = dict(info, final_obs=info["final_obs"].copy())
            for i, flare in zip(final_ids, final_flare, strict=True):
                info["final_obs"][i] = with_flare(info["final_obs"][i], flare)
        if self._autoreset == AutoresetMode.NEXT_STEP:
            restart, self._restart_next = self._restart_next, done
        elif self._autoreset == AutoresetMode.SAME_STEP:
            restart = done
        else:
            restart = np.zeros(self.num_envs, dtype=bool)
        self._flare = self._history.push(features[: self.num_envs], restart)
        return with_flare(observation, self._flare.copy()), reward, terminated, truncated, info

    def _final_ids(self, info: dict[str, Any]) -> np.ndarray:
        """Envs whose final (pre-reset) observation a same-step autoreset put in `info`."""
        if self._autoreset != AutoresetMode.SAME_STEP or "final_obs" not in info:
            return np.empty(0, dtype=np.intp)
        return np.flatnonzero(info["_final_obs"])
