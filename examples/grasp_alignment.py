"""Where a policy's hand is against the planned grasp when its second fingertip touches, and
whether the episode lifts: the diagnosis of the base's failures in the README ("Learning").

For each seeded, deterministic episode it prints how the episode ended and the hand frame's
offset from the planned grasp pose, in the grasp's frame (x: thumb to fingers, z: the approach),
at the step the second fingertip touches the object; then the lift rate by that x offset.

Run: MUJOCO_GL=egl python examples/grasp_alignment.py [--checkpoint procedural] \
    [--obj bleach_cleanser] [--seed 50000] [--episodes 50] [--demonstrations]
"""

from __future__ import annotations

import argparse
import sys

import numpy as np
from icub_grasp_env.demonstrations import DemonstrationPolicy
from icub_grasp_env.errors import IcubGraspError
from resprect_agent import TrainedPolicy
from resprect_agent.errors import ResprectError

BINS = ((0.0, 0.005), (0.005, 0.01), (0.01, np.inf))  # m of |x| offset


def episode(env, act, seed: int, demo: DemonstrationPolicy | None) -> tuple[str, np.ndarray | None]:
    """(how it ended, the grasp-frame offset at the second touch, None if it never came)."""
    obs, _ = env.reset(seed=seed)
    if demo is not None:
        demo.reset(env)
    grasp = env.unwrapped.episode_start.grasp
    offset, info = None, {}
    for _ in range(env.spec.max_episode_steps):
        obs, _, terminated, truncated, info = env.step(act(obs))
        if offset is None and obs["touch"].sum() >= 2:
            offset = grasp.rotation.T @ (obs["cartesian"][:3] - grasp.position)
        if terminated or truncated:
            break
    return str(info.get("termination") or "time_limit"), offset


def main() -> None:
    """Print each episode's end and offset, then the lift rate by offset."""
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--checkpoint", default="procedural", help="shipped base name or checkpoint")
    p.add_argument("--obj", default="bleach_cleanser")
    p.add_argument("--seed", type=int, default=50000, help="seed of the first episode")
    p.add_argument("--episodes", type=int, default=50)
    p.add_argument("--max-episode-steps", type=int, default=400)
    p.add_argument("--demonstrations", action="store_true", help="the scripted pipeline instead")
    args = p.parse_args()
    policy = TrainedPolicy.load(args.checkpoint)
    env = policy.make_env(obj=args.obj, max_episode_steps=args.max_episode_steps)
    demo = None
    if args.demonstrations:
        demo = DemonstrationPolicy(close_steps=policy.config.demo_close_steps)
    act = demo.act if demo is not None else policy
    rows = []
    for seed in range(args.seed, args.seed + args.episodes):
        end, offset = episode(env, act, seed, demo)
        shown = "never" if offset is None else " ".join(f"{1000 * v:+6.1f}" for v in offset)
        print(f"seed {seed}: {end:<12} offset at the 2nd touch (mm, x y z): {shown}", flush=True)
        rows.append((end == "success", np.inf if offset is None else abs(offset[0])))
    lifted, off = np.array(rows).T
    print(f"lifted {lifted.mean():.2f} of {len(rows)}; {np.isinf(off).sum()} never touched twice")
    for low, high in BINS:
        sel = (off >= low) & (off < high)
        rate = f"{lifted[sel].mean():.2f}" if sel.any() else "-"
        span = f"[{1000 * low:.0f}, {1000 * high:.0f}) mm"
        print(f"  |x| in {span}: {sel.sum():3d} episodes, lifted {rate}")


if __name__ == "__main__":
    try:
        main()
    except (ResprectError, IcubGraspError) as err:  # a wrong checkpoint or object name
        sys.exit(f"error: {err}")
