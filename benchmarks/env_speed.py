"""ICubGrasp-v0 speed: env steps/s (state mode), reset time, and env cost vs its raw physics.

The raw rate replays the same episode's controls through `mj_step(model, data, nstep=5)` from the
same start state, so both loops simulate identical states; each loop runs `--repeats` times and
the fastest run counts (the machine is shared). Two episodes: random actions, and the scripted
demonstration (contact-rich, cartesian target still while the hand closes).
Run: python benchmarks/env_speed.py [--obj mustard_bottle]
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("MUJOCO_GL", "egl")

import gymnasium as gym
import mujoco
import numpy as np
from icub_grasp_env.demonstrations import DemonstrationPolicy
from icub_grasp_env.registration import register_all

STATE = mujoco.mjtState.mjSTATE_INTEGRATION
MAX_STEPS = 1000


def _episode(env, seed: int, scripted: bool) -> tuple[float, np.ndarray, np.ndarray]:
    """Seconds spent in env.step, the controls after each step, and the start state."""
    obs, _ = env.reset(seed=seed)
    policy = DemonstrationPolicy() if scripted else None
    if policy is not None:
        policy.reset(env)
    rng = np.random.default_rng(seed)
    model, data = env.model, env.data
    start = np.empty(mujoco.mj_stateSize(model, STATE))
    mujoco.mj_getState(model, data, start, STATE)
    controls, elapsed = [], 0.0
    for _ in range(MAX_STEPS):
        action = policy.act(obs) if policy else rng.uniform(-1, 1, 15).astype(np.float32)
        begin = time.perf_counter()
        obs, _, terminated, truncated, _ = env.step(action)
        elapsed += time.perf_counter() - begin
        controls.append(data.ctrl.copy())
        if terminated or truncated:
            break
    return elapsed, np.array(controls), start


def _raw(env, controls: np.ndarray, start: np.ndarray) -> float:
    """Seconds for the same physics: the controls replayed through 5 mj_step per env step."""
    model, data = env.model, env.data
    mujoco.mj_setState(model, data, start, STATE)
    begin = time.perf_counter()
    for ctrl in controls:
        data.ctrl[:] = ctrl
        mujoco.mj_step(model, data, nstep=env.frame_skip)
    return time.perf_counter() - begin


def main() -> None:
    """Print the figures."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--obj", default="mustard_bottle")
    parser.add_argument("--resets", type=int, default=10)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()

    register_all()
    env = gym.make("ICubGrasp-v0", obj=args.obj).unwrapped
    env.reset(seed=0)  # compiles the scene and warms the renderer up
    begin = time.perf_counter()
    for seed in range(args.resets):
        env.reset(seed=seed)
    reset_s = (time.perf_counter() - begin) / args.resets
    print(f"object {args.obj}; reset time {reset_s * 1000:.0f} ms (mean of {args.resets} seeds)")

    for name, scripted, seed in (("random actions", False, 0), ("scripted demonstration", True, 1)):
        runs = [_episode(env, seed, scripted) for _ in range(args.repeats)]
        env_s = min(r[0] for r in runs)
        controls, start = runs[0][1], runs[0][2]
        raw_s = min(_raw(env, controls, start) for _ in range(args.repeats))
        steps = len(controls)
        print(
            f"{name:23s}: {steps} steps, env {steps / env_s:.0f} steps/s, raw physics "
            f"{steps / raw_s:.0f} steps/s, env cost / physics cost {env_s / raw_s:.2f} "
            "(target <= 1.3)"
        )
    env.close()


if __name__ == "__main__":
    main()
