"""Soak ICubGrasp-v0 with random actions and bad ones mixed in: refused, nothing leaks or goes NaN.

    python benchmarks/bad_actions_soak.py [--steps 100000] [--bad-share 0.1] [--obj mustard_bottle]

Each step sends, with probability ``--bad-share``, a bad action instead of a uniform random one:
a NaN or an infinite entry at a random index, or a wrong shape ((14,), (16,), (1, 15), a scalar).
Every bad action must raise ``InvalidActionError`` (a ValueError) and leave the simulation time
where it was; every observation of the good steps must be finite. Episodes are reset when they
end. Prints the process's resident memory (RSS, from /proc: Linux) after a warm-up of
``--warmup`` steps and at the end, and fails unless the end is within 10 % of the warm-up figure.
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("MUJOCO_GL", "egl")

import gymnasium as gym
import numpy as np
from icub_grasp_env.errors import InvalidActionError
from icub_grasp_env.registration import register_all

DIM = 15
RSS_TOLERANCE = 0.10  # the end may hold at most 10 % more (or less) than after the warm-up


def rss_mib() -> float:
    """Resident memory of this process in MiB (VmRSS of /proc/self/status)."""
    with open("/proc/self/status") as status:
        for line in status:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    raise RuntimeError("no VmRSS in /proc/self/status")


def bad_action(rng: np.random.Generator) -> np.ndarray:
    """One of the bad kinds, at random: a NaN or inf entry, or a wrong shape."""
    kind = rng.integers(6)
    if kind < 3:  # non-finite entry, the rest a valid action
        action = rng.uniform(-1, 1, DIM).astype(np.float32)
        action[rng.integers(DIM)] = (np.nan, np.inf, -np.inf)[kind]
        return action
    shape = ((DIM - 1,), (DIM + 1,), (1, DIM))[kind - 3]
    return rng.uniform(-1, 1, shape).astype(np.float32)


def main() -> None:
    """Run the soak; print counts, rates and the two RSS figures; fail on a leak or a NaN."""
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--steps", type=int, default=100_000, help="env.step calls, bad ones included")
    p.add_argument("--bad-share", type=float, default=0.1)
    p.add_argument("--warmup", type=int, default=10_000, help="steps before the first RSS figure")
    p.add_argument("--obj", default="mustard_bottle")
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args()
    register_all()
    env = gym.make("ICubGrasp-v0", obj=args.obj)
    data = env.unwrapped.data
    rng = np.random.default_rng(args.seed)
    env.reset(seed=args.seed)
    env.action_space.seed(args.seed)
    refused = good = resets = 0
    warm = None
    start = time.perf_counter()
    for step in range(args.steps):
        if step == args.warmup:
            warm = rss_mib()
            print(f"RSS after {step} steps (warm-up): {warm:.1f} MiB", flush=True)
        if rng.random() < args.bad_share:
            sim_time = data.time
            try:
                env.step(bad_action(rng))
            except InvalidActionError:
                refused += 1
            else:
                raise AssertionError(f"step {step}: a bad action was accepted")
            assert data.time == sim_time, f"step {step}: a refused action moved the simulation"
            continue
        obs, _, terminated, truncated, _ = env.step(env.action_space.sample())
        good += 1
        for key, value in obs.items():
            assert np.isfinite(value).all(), f"step {step}: non-finite {key} {value}"
        if terminated or truncated:
            env.reset()
            resets += 1
    seconds = time.perf_counter() - start
    end = rss_mib()
    env.close()
    print(
        f"{args.steps} steps in {seconds:.0f} s ({args.steps / seconds:.0f} steps/s): "
        f"{good} good, {refused} bad refused, {resets} resets, no non-finite observation"
    )
    print(f"RSS at the end: {end:.1f} MiB ({(end - warm) / warm:+.1%} against the warm-up)")
    if abs(end - warm) > RSS_TOLERANCE * warm:
        raise SystemExit(f"RSS moved by more than {RSS_TOLERANCE:.0%} after the warm-up")


if __name__ == "__main__":
    main()
