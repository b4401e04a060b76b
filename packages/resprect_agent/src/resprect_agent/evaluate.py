"""Evaluate a trained checkpoint: deterministic, seeded episodes on an object.

python -m resprect_agent.evaluate --checkpoint RUN/checkpoints/last.pt --obj NAME --episodes 100
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from resprect_agent.core.evaluate import EvalResult, evaluate
from resprect_agent.errors import ResprectError
from resprect_agent.policy import TrainedPolicy


def evaluate_checkpoint(
    path: Path,
    obj: str | None,
    episodes: int,
    seed: int,
    device: str = "cpu",
    max_episode_steps: int | None = None,
) -> EvalResult:
    """Success rate, mean return and length of the checkpoint's deterministic policy."""
    policy = TrainedPolicy.load(path, device)
    env = policy.make_env(obj, max_episode_steps)
    result = evaluate(env, policy, episodes, seed)
    env.close()
    return result


def main(argv: list[str] | None = None) -> int:
    """Entry point; bad input exits with status 2 and one line on stderr."""
    from icub_grasp_env.errors import IcubGraspError

    p = argparse.ArgumentParser(prog="python -m resprect_agent.evaluate", description=__doc__)
    p.add_argument(
        "--checkpoint",
        type=Path,
        required=True,
        help="checkpoint file (RUN/checkpoints/last.pt, or best.pt: the best evaluation of a SAC "
        "method's run), "
        "a run folder (its last.pt), or a shipped base's name (procedural)",
    )
    p.add_argument("--obj", help="object (default: the one it was trained on)")
    p.add_argument("--episodes", type=int, default=100, help="seeded episodes (default 100)")
    p.add_argument(
        "--seed", type=int, default=10_000, help="seed of the first episode (default 10000)"
    )
    p.add_argument("--device", default="cpu", help="torch device (default cpu)")
    p.add_argument("--max-episode-steps", type=int)
    args = p.parse_args(argv)
    if args.episodes < 1:
        p.error(f"--episodes is {args.episodes}; give 1 or more")
    try:
        r = evaluate_checkpoint(
            args.checkpoint, args.obj, args.episodes, args.seed, args.device, args.max_episode_steps
        )
    except (ResprectError, IcubGraspError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    print(
        f"success rate {r.success_rate:.3f} over {len(r.returns)} episodes, "
        f"mean return {r.mean_return:.2f}, mean length {r.mean_length:.1f}; ended by "
        + ", ".join(f"{end} {share:.2f}" for end, share in r.ends.items())
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
