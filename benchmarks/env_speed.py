"""ICubGrasp-v0 speed: env steps/s (state mode), reset time, and env cost vs its raw physics.

The raw rate replays each episode's controls through `mj_step(model, data, nstep=frame_skip)`
(5 physics steps per env step) on the env's own model from the episode's start state, so both
loops simulate identical states. Each mode runs `--episodes` seeded episodes `--repeats` times,
each episode's env run followed at once by its raw replay; the median repeat's ratio counts and
the range is printed beside it (the machine is shared and its speed drifts). Three
modes: random actions; small random actions (0.2 x), where the physics is cheap and the Python
overhead shows; and the scripted demonstration (contact-rich, cartesian target still while the
hand closes). The reset time is printed for the superquadric planner and, where VGN's weights are
found (`--vgn-weights`, $ICUB_GRASP_VGN_WEIGHTS, or ../shared/data/vgn/vgn_conv.pth beside the
repository), for the VGN planner (its network on the CPU, torch at the process's thread count).
Run: python benchmarks/env_speed.py [--obj mustard_bottle] [--episodes 3] [--repeats 5]
[--vgn-weights PATH]
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("MUJOCO_GL", "egl")

import gymnasium as gym
import mujoco
import numpy as np
from grasp_physics import SHARED_VGN_WEIGHTS  # this folder's sibling script
from icub_grasp_env.demonstrations import DemonstrationPolicy
from icub_grasp_env.registration import register_all

STATE = mujoco.mjtState.mjSTATE_INTEGRATION
MAX_STEPS = 1000


MODES = {"random actions": 1.0, "small actions (0.2x)": 0.2, "scripted demonstration": None}
"""Mode name -> the scale of uniform random actions (None: the scripted demonstration)."""


def _episode(env, seed: int, scale: float | None) -> tuple[float, np.ndarray, np.ndarray]:
    """Seconds spent in env.step, the controls after each step, and the start state."""
    obs, _ = env.reset(seed=seed)
    policy = DemonstrationPolicy() if scale is None else None
    if policy is not None:
        policy.reset(env)
    rng = np.random.default_rng(seed)
    model, data = env.model, env.data
    start = np.empty(mujoco.mj_stateSize(model, STATE))
    mujoco.mj_getState(model, data, start, STATE)
    controls, elapsed = [], 0.0
    for _ in range(MAX_STEPS):
        action = policy.act(obs) if policy else rng.uniform(-scale, scale, 15).astype(np.float32)
        begin = time.perf_counter()
        obs, _, terminated, truncated, _ = env.step(action)
        elapsed += time.perf_counter() - begin
        controls.append(data.ctrl.copy())
        if terminated or truncated:
            break
    return elapsed, np.array(controls), start


def _raw(env, controls: np.ndarray, start: np.ndarray) -> float:
    """Seconds for the same physics: the controls replayed through frame_skip mj_step each."""
    model, data = env.model, env.data
    mujoco.mj_setState(model, data, start, STATE)
    begin = time.perf_counter()
    for ctrl in controls:
        data.ctrl[:] = ctrl
        mujoco.mj_step(model, data, nstep=env.frame_skip)
    return time.perf_counter() - begin


def _compare(
    env, seeds: range, scale: float | None, repeats: int
) -> tuple[int, float, float, list[float]]:
    """Env steps; env and raw seconds of the median repeat; each repeat's env / raw ratio.

    Each episode's env run is followed at once by its raw replay, so that both halves of a
    ratio see the same machine state (this VM's speed moves 2x within minutes).
    """
    recorded = [_episode(env, seed, scale)[1:] for seed in seeds]
    runs = []
    for _ in range(repeats):
        env_s = raw_s = 0.0
        for seed, (controls, start) in zip(seeds, recorded, strict=True):
            env_s += _episode(env, seed, scale)[0]
            raw_s += _raw(env, controls, start)
        runs.append((env_s / raw_s, env_s, raw_s))
    runs.sort()
    _, env_s, raw_s = runs[len(runs) // 2]
    steps = sum(len(controls) for controls, _ in recorded)
    return steps, env_s, raw_s, [ratio for ratio, _, _ in runs]


def _reset_ms(env, resets: int) -> float:
    """Mean milliseconds of seeded resets 0..resets-1, after one (seed 0) that compiles the scene
    and warms the renderer up."""
    env.reset(seed=0)
    begin = time.perf_counter()
    for seed in range(resets):
        env.reset(seed=seed)
    return (time.perf_counter() - begin) / resets * 1000


def main() -> None:
    """Print the figures."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--obj", default="mustard_bottle")
    parser.add_argument("--resets", type=int, default=10)
    parser.add_argument("--episodes", type=int, default=3)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--vgn-weights", default=None, help="VGN's vgn_conv.pth")
    args = parser.parse_args()

    register_all()
    env = gym.make("ICubGrasp-v0", obj=args.obj).unwrapped
    reset_ms = _reset_ms(env, args.resets)
    print(f"object {args.obj}; reset time {reset_ms:.0f} ms (mean of {args.resets} seeds)")
    weights = args.vgn_weights or os.environ.get("ICUB_GRASP_VGN_WEIGHTS") or SHARED_VGN_WEIGHTS
    if os.path.isfile(weights):
        vgn = gym.make("ICubGrasp-v0", obj=args.obj, grasp_planner="vgn", vgn_weights=weights)
        vgn_ms = _reset_ms(vgn.unwrapped, args.resets)
        print(
            f"object {args.obj}; reset time with VGN {vgn_ms:.0f} ms (mean of {args.resets} "
            "seeds; target < 250 ms)"
        )
        vgn.close()
    else:
        print(f"reset time with VGN: skipped, no weights at {weights} (--vgn-weights PATH)")

    seeds = range(args.episodes)
    for name, scale in MODES.items():
        steps, env_s, raw_s, ratios = _compare(env, seeds, scale, args.repeats)
        print(
            f"{name:23s}: {steps} steps in {len(seeds)} episodes, env {steps / env_s:.0f} "
            f"steps/s, raw physics {steps / raw_s:.0f} steps/s, env cost / physics cost "
            f"{env_s / raw_s:.2f} (median of {len(ratios)}, range {ratios[0]:.2f}-"
            f"{ratios[-1]:.2f}; target <= 1.3)"
        )
    env.close()


if __name__ == "__main__":
    main()
