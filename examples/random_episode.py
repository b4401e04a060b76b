"""One ICubGrasp-v0 episode with random actions, then one with the scripted demonstration.

Run: MUJOCO_GL=egl python examples/random_episode.py [--obj mustard_bottle] [--seed 0]
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import icub_grasp_env  # noqa: F401  (registers ICubGrasp-v0)
import numpy as np
from icub_grasp_env.demonstrations import DemonstrationPolicy


def run_episode(env: gym.Env, seed: int, policy: DemonstrationPolicy | None) -> None:
    """Play one episode and print its length, return and how it ended."""
    obs, info = env.reset(seed=seed)
    if policy is not None:
        policy.reset(env)
    total, steps, done = 0.0, 0, False
    while not done:
        action = env.action_space.sample() if policy is None else policy.act(obs)
        obs, reward, terminated, truncated, info = env.step(action)
        total, steps, done = total + reward, steps + 1, terminated or truncated
    name = "random" if policy is None else "scripted"
    print(
        f"{name:8s} {info['object']}: {steps} steps, return {total:.2f}, "
        f"end {info['termination'] or 'truncated'}, success {info['is_success']}"
    )


def main() -> None:
    """Parse the arguments and play both episodes."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--obj", default="mustard_bottle")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    env = gym.make("ICubGrasp-v0", obj=args.obj)
    env.action_space.seed(args.seed)
    run_episode(env, args.seed, None)
    run_episode(env, args.seed, DemonstrationPolicy())
    print("superquadric centre estimate:", np.round(env.unwrapped.episode_start.center, 3))
    env.close()


if __name__ == "__main__":
    main()
