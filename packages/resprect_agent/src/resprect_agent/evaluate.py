"""Evaluate a trained checkpoint: deterministic, seeded episodes on an object.

python -m resprect_agent.evaluate --checkpoint RUN/checkpoints/last.pt --obj NAME --episodes 100
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

from resprect_agent.config import from_dict
from resprect_agent.core.checkpoint import load_checkpoint
from resprect_agent.core.evaluate import EvalResult, evaluate
from resprect_agent.core.flatten import ObsFlattener
from resprect_agent.core.sac import resolve_device
from resprect_agent.env_factory import EnvSpec, make_env
from resprect_agent.errors import ResprectError
from resprect_agent.methods import Context, get_method
from resprect_agent.methods.base_policy import BasePolicy, check_spaces


def evaluate_checkpoint(
    path: Path,
    obj: str | None,
    episodes: int,
    seed: int,
    device: str = "cpu",
    max_episode_steps: int | None = None,
) -> EvalResult:
    """Success rate, mean return and length of the checkpoint's deterministic policy."""
    contents = load_checkpoint(path)
    method = get_method(contents["method"])
    spec = EnvSpec(**contents["env_spec"])
    spec = dataclasses.replace(
        spec,
        obj=obj or spec.obj,
        max_episode_steps=max_episode_steps or spec.max_episode_steps,
    )
    dev = resolve_device(device)
    ctx = Context(from_dict(contents["config"], str(path)), dev, seed, lambda o: make_env(spec, o))
    ctx.base = contents["base"]
    env = method.wrap_env(make_env(spec, None, str(dev)), ctx)
    flatten = ObsFlattener(env.observation_space)
    check_spaces(contents["spaces"], flatten, env.action_space, f"checkpoint {path}")
    result = evaluate(env, BasePolicy(contents, dev), episodes, seed)
    env.close()
    return result


def main(argv: list[str] | None = None) -> int:
    """Entry point; bad input exits with status 2 and one line on stderr."""
    from icub_grasp_env.errors import IcubGraspError

    p = argparse.ArgumentParser(prog="python -m resprect_agent.evaluate", description=__doc__)
    p.add_argument("--checkpoint", type=Path, required=True)
    p.add_argument("--obj", help="object (default: the one it was trained on)")
    p.add_argument("--episodes", type=int, default=100)
    p.add_argument("--seed", type=int, default=10_000, help="seed of the first episode")
    p.add_argument("--device", default="cpu")
    p.add_argument("--max-episode-steps", type=int)
    args = p.parse_args(argv)
    try:
        r = evaluate_checkpoint(
            args.checkpoint, args.obj, args.episodes, args.seed, args.device, args.max_episode_steps
        )
    except (ResprectError, IcubGraspError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    print(
        f"success rate {r.success_rate:.3f} over {len(r.returns)} episodes, "
        f"mean return {r.mean_return:.2f}, mean length {r.mean_length:.1f}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
