"""Training throughput: env steps/s of a whole SAC run, ours against Stable-Baselines3's, one run.

    python benchmarks/train_speed.py [--obj mustard_bottle] [--steps 4000] [--repeats 2]

Both train SAC from scratch on the same env (``ICubGrasp-v0`` at the ``cpu`` preset's settings:
hand-frame state observation, 2x256 networks, batch 256, 10 gradient steps every 10 env steps,
learning from step 0, alpha from 0.01 with target entropy -15, a 100k buffer), with the same
episode cap (``--max-episode-steps``), on one torch thread. Each run is timed whole: env
construction, collection, updates, TensorBoard logging, ``--eval-episodes`` deterministic
evaluation episodes and a checkpoint (with the replay buffer) every ``--every`` steps. Ours is
``python -m resprect_agent.train --method sac``; SB3's is ``SAC("MlpPolicy")`` on the flattened
observation with ``EvalCallback`` and ``CheckpointCallback(save_replay_buffer=True)``. Runs
alternate ``--repeats`` times (the machine is shared) and the median rate of each is printed with
ours / SB3's. The policies differ (their seeds differ), so episode lengths and resets do too.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import gymnasium as gym
import torch
from resprect_agent.config import PRESETS
from resprect_agent.env_factory import EnvSpec, make_env
from resprect_agent.train import main as train_main
from sb3_peer import sb3_sac_kwargs

CPU = PRESETS["cpu"]


def ours(args: argparse.Namespace, out: Path) -> float:
    """Seconds of one training run of ours."""
    argv = [
        "--method", "sac", "--obj", args.obj, "--preset", "cpu", "--out", str(out),
        "--overwrite", "--no-progress", "--device", "cpu", "--seed", "0",
        "--total-timesteps", str(args.steps), "--max-episode-steps", str(args.max_episode_steps),
        "--set", f"eval_every={args.every}", "--set", f"checkpoint_every={args.every}",
        "--set", f"log_every={min(args.every, CPU.log_every)}",
        "--set", f"eval_episodes={args.eval_episodes}", "--set", "torch_threads=1",
    ]  # fmt: skip
    start = time.perf_counter()
    if train_main(argv) != 0:
        raise SystemExit("our training run failed")
    return time.perf_counter() - start


def sb3(args: argparse.Namespace, out: Path) -> float:
    """Seconds of one training run of Stable-Baselines3's SAC with the same settings."""
    from stable_baselines3 import SAC
    from stable_baselines3.common.callbacks import CheckpointCallback, EvalCallback
    from stable_baselines3.common.monitor import Monitor

    start = time.perf_counter()
    spec = EnvSpec(obj=args.obj, max_episode_steps=args.max_episode_steps, hand_frame=True)
    env = Monitor(gym.wrappers.FlattenObservation(make_env(spec)))
    eval_env = Monitor(gym.wrappers.FlattenObservation(make_env(spec)))
    model = SAC("MlpPolicy", env, **sb3_sac_kwargs(tensorboard_log=str(out / "tensorboard")))
    callbacks = [
        EvalCallback(eval_env, n_eval_episodes=args.eval_episodes, eval_freq=args.every, verbose=0),
        CheckpointCallback(args.every, str(out / "checkpoints"), save_replay_buffer=True),
    ]
    model.learn(args.steps, callback=callbacks)
    return time.perf_counter() - start


def main() -> None:
    """Alternate the two runs, print each one's median env steps/s and the ratio."""
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--obj", default="mustard_bottle")
    p.add_argument("--steps", type=int, default=4000, help="env steps of training per run")
    p.add_argument("--every", type=int, default=2000, help="env steps between eval + checkpoint")
    p.add_argument("--eval-episodes", type=int, default=2)
    p.add_argument("--max-episode-steps", type=int, default=300)
    p.add_argument("--repeats", type=int, default=2)
    args = p.parse_args()
    try:
        import stable_baselines3  # noqa: F401
    except ImportError:
        raise SystemExit("needs Stable-Baselines3: pip install -e '.[bench]'") from None
    torch.set_num_threads(1)
    runs = {"ours": ours, "sb3": sb3}
    rates: dict[str, list[float]] = {name: [] for name in runs}
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.repeats):
            for name, run in runs.items():
                seconds = run(args, Path(tmp) / f"{name}-{i}")
                rates[name].append(args.steps / seconds)
                print(f"  {name} run {i}: {seconds:.1f} s, {rates[name][-1]:.1f} env steps/s")
    med = {name: statistics.median(r) for name, r in rates.items()}
    print(
        f"{args.obj}, {args.steps} steps, eval + checkpoint every {args.every}: "
        f"sb3 {med['sb3']:.1f} env steps/s | ours {med['ours']:.1f} env steps/s "
        f"({med['ours'] / med['sb3']:.2f}x)"
    )


if __name__ == "__main__":
    main()
