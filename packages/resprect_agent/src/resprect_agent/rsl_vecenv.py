"""rsl_rl's ``VecEnv`` over a Gymnasium vector env (rsl-rl-lib, the ``ppo`` extra).

rsl_rl's interface: observations are a TensorDict of named groups (``policy``: every observation
key but the privileged ones, flattened in ``core.flatten``'s sorted key order; ``privileged``:
ICubGrasp-v0's true ``object_pose`` where the env gives it, for an asymmetric critic), ``step``
returns observations, rewards, dones and extras, and the envs reset themselves: an env whose
episode ended returns the first observation of its next one (Gymnasium's ``SAME_STEP``
autoreset). ``dones`` is 1 where an episode ended, terminated or truncated;
``extras["time_outs"]`` is 1 where it was truncated and not terminated, the steps rsl_rl's PPO
bootstraps. Actions are clipped to the action space (rsl_rl's Gaussian policy is unbounded).
"""

from __future__ import annotations

from collections import deque
from typing import Any, NamedTuple

import gymnasium as gym
import numpy as np
import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from resprect_agent.core.evaluate import episode_end
from resprect_agent.errors import EnvSetupError

PRIVILEGED = ("object_pose",)  # observation keys only the critic's group holds


class EpisodeEnd(NamedTuple):
    """One finished training episode: return, length, success and how it ended (episode_end)."""

    ret: float
    length: int
    success: bool
    end: str


class ObsGroups:
    """Observations (one, or a batch of ``n``) as rsl_rl's TensorDict of observation groups."""

    def __init__(self, space: gym.spaces.Space) -> None:
        if isinstance(space, gym.spaces.Dict):
            keys = sorted(space.spaces)
            self.keys: dict[str, list[str] | None] = {
                "policy": [k for k in keys if k not in PRIVILEGED]
            }
            if any(k in PRIVILEGED for k in keys):
                self.keys["privileged"] = [k for k in keys if k in PRIVILEGED]
        elif isinstance(space, gym.spaces.Box):
            self.keys = {"policy": None}  # the Box observation itself
        else:
            raise EnvSetupError(f"observation space {space} is neither Dict nor Box")

    def __call__(
        self, obs: Any, n: int, device: torch.device, groups: tuple[str, ...] | None = None
    ) -> TensorDict:
        """The named ``groups`` (default: all) of ``obs``, each a float32 (n, dim) tensor."""
        tensors = {}
        for group in groups or tuple(self.keys):
            keys = self.keys[group]
            parts = [obs] if keys is None else [obs[k] for k in keys]
            flat = [np.asarray(p, dtype=np.float32).reshape(n, -1) for p in parts]
            tensors[group] = torch.from_numpy(np.concatenate(flat, axis=1))
        return TensorDict(tensors, batch_size=[n], device=device)


class RslVecEnv(VecEnv):
    """A Gymnasium vector env in ``SAME_STEP`` autoreset mode as an rsl_rl ``VecEnv``; the last
    ``window`` finished episodes are kept in ``recent`` (``episodes`` counts them all)."""

    def __init__(
        self,
        env: gym.vector.VectorEnv,
        seed: int,
        window: int,
        device: torch.device,
        max_episode_length: int,
    ) -> None:
        if env.metadata.get("autoreset_mode") != gym.vector.AutoresetMode.SAME_STEP:
            raise EnvSetupError("rsl_rl needs a vector env with autoreset_mode=SAME_STEP")
        space = env.single_action_space
        if not isinstance(space, gym.spaces.Box):
            raise EnvSetupError(f"action space {space}; rsl_rl's PPO here needs a Box")
        self.env, self.device, self.cfg = env, torch.device(device), {}
        self.num_envs = env.num_envs
        self.num_actions = int(np.prod(space.shape))
        self.max_episode_length = max_episode_length
        self.low = torch.as_tensor(space.low, dtype=torch.float32, device=self.device)
        self.high = torch.as_tensor(space.high, dtype=torch.float32, device=self.device)
        self.groups = ObsGroups(env.single_observation_space)
        self.episode_length_buf = torch.zeros(self.num_envs, dtype=torch.long, device=self.device)
        self.recent: deque[EpisodeEnd] = deque(maxlen=window)
        self.episodes = 0
        self._returns = np.zeros(self.num_envs)
        obs, _ = env.reset(seed=seed)
        self._obs = self.groups(obs, self.num_envs, self.device)

    def get_observations(self) -> TensorDict:
        """The current observations of every env."""
        return self._obs

    def clip(self, actions: torch.Tensor) -> np.ndarray:
        """Actions clipped to the action space, as the env takes them."""
        return torch.clamp(actions, self.low, self.high).cpu().numpy()

    def step(self, actions: torch.Tensor) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict]:
        """One step of every env: observations, rewards, dones and ``{"time_outs": ...}``."""
        obs, rewards, terminated, truncated, infos = self.env.step(self.clip(actions))
        self._obs = self.groups(obs, self.num_envs, self.device)
        dones = np.logical_or(terminated, truncated)
        self.episode_length_buf += 1
        self._returns += rewards
        for i in np.flatnonzero(dones):
            info = final_info(infos, i)
            self.recent.append(
                EpisodeEnd(
                    float(self._returns[i]),
                    int(self.episode_length_buf[i]),
                    bool(info.get("is_success", False)),
                    episode_end(bool(terminated[i]), info),
                )
            )
            self.episodes += 1
        self._returns[dones] = 0.0
        self.episode_length_buf[torch.from_numpy(dones).to(self.device)] = 0
        time_outs = np.logical_and(truncated, np.logical_not(terminated))
        return (
            self._obs,
            torch.as_tensor(rewards, dtype=torch.float32, device=self.device),
            torch.as_tensor(dones, dtype=torch.long, device=self.device),
            {"time_outs": torch.as_tensor(time_outs, dtype=torch.long, device=self.device)},
        )

    def close(self) -> None:
        """Close the vector env (its worker processes, in async mode)."""
        self.env.close()


def final_info(infos: dict[str, Any], i: int) -> dict[str, Any]:
    """The info of env ``i``'s last step of the episode that just ended (``SAME_STEP`` mode)."""
    final = infos.get("final_info", {})
    return {
        key: value[i]
        for key, value in final.items()
        if not key.startswith("_") and isinstance(value, np.ndarray) and final[f"_{key}"][i]
    }
