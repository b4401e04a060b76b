"""Flare (docs/task.md section 6): features of frames t-2, t-1, t and their differences, per env.

flare(t) = [f(t-2), d(t-1), f(t-1), d(t), f(t)] with d(t) = f(t-1) - f(t). At the first frame of
an episode the missing past frames are that frame itself, which gives [f, 0, f, 0, f]. Each env
keeps its last two features, so a frame is encoded once and never again.
"""

from __future__ import annotations

import numpy as np

FLARE_SLOTS = 5


def flare_dim(feature_dim: int) -> int:
    """Width of the flare vector for features of width `feature_dim` (5 x D)."""
    return FLARE_SLOTS * feature_dim


class FlareHistory:
    """The last two features of each of `num_envs` envs and the flare vector they make."""

    def __init__(self, num_envs: int, feature_dim: int) -> None:
        self.num_envs = num_envs
        self.feature_dim = feature_dim
        self._previous = np.zeros((num_envs, feature_dim), dtype=np.float32)  # f(t-1)
        self._before = np.zeros((num_envs, feature_dim), dtype=np.float32)  # f(t-2)

    def push(
        self,
        features: np.ndarray,
        restart: np.ndarray | bool,
        env_ids: np.ndarray | None = None,
    ) -> np.ndarray:
        """Append the newest features f(t) (k, D) of envs `env_ids` (all by default); flare (k, 5D).

        `restart` (bool or (k,) mask) marks a first frame of an episode: that env's past is
        forgotten and its flare is [f, 0, f, 0, f].
        """
        ids = np.arange(self.num_envs) if env_ids is None else np.asarray(env_ids, dtype=np.intp)
        current = np.asarray(features, dtype=np.float32)
        if current.shape != (ids.size, self.feature_dim):
            raise ValueError(
                f"FlareHistory.push: expected features of shape {(ids.size, self.feature_dim)}, "
                f"got {current.shape}"
            )
        restart = np.broadcast_to(np.asarray(restart, dtype=bool), (ids.size,))
        before = np.where(restart[:, None], current, self._before[ids])
        previous = np.where(restart[:, None], current, self._previous[ids])
        flare = np.concatenate(
            [before, before - previous, previous, previous - current, current], axis=1
        )
        self._before[ids] = previous
        self._previous[ids] = current
        return flare
