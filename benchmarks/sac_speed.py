"""SAC update rate: ours (hand-written and autograd backward) against Stable-Baselines3's SAC.

    python benchmarks/sac_speed.py [--device cpu|cuda] [--threads N] [--case cpu paper state-2048]

Both sample minibatches of 256 from a filled replay buffer and run full SAC gradient steps (twin
critics, actor, entropy coefficient, polyak targets), action 15-D. Each case pairs a network size
with the observation it is trained on here:

    cpu         2x256 on the 23-D state: the ``cpu`` preset, no visual features
    paper       2x2048 on the state + MAE FLARE features (23 + 5 x 1024 = 5143-D): the paper's
                setting, the ``paper`` preset with ``--features mae``
    state-2048  2x2048 on the 23-D state: no preset pairs these; shown for completeness

Many short repeats alternate between the runs so that load on a shared machine hits all alike;
the median rate of the repeats is printed, with our rate / SB3's. Only the gradient steps are
timed: SB3's ``model.train(gradient_steps=n, batch_size=256)`` on a filled buffer against our
``SAC.train(buffer, n)``. "ours fp32" is the like-for-like comparison (both float32); "ours bf16"
is our optional bfloat16 compute (``--set bf16=true``); "ours autograd" is the same float32 update
with torch autograd's gradients (``--set backward=autograd``), and "manual/autograd" the ratio of
the "ours fp32" rate to it.
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym
import numpy as np
import torch
from resprect_agent.config import Config
from resprect_agent.core.buffer import ReplayBuffer
from resprect_agent.core.sac import SAC
from resprect_agent.features.flare import flare_dim
from resprect_agent.features.vit import VIT_SHAPES

STATE_DIM, ACT_DIM, BATCH, FILL = 23, 15, 256, 20_000
MAE_DIM = STATE_DIM + flare_dim(VIT_SHAPES["vit_l"].embed_dim)
CASES = {"cpu": (256, STATE_DIM), "paper": (2048, MAE_DIM), "state-2048": (2048, STATE_DIM)}


class ShapeEnv(gym.Env):
    """An env with the right spaces for SB3 to build its networks; never stepped."""

    def __init__(self, obs_dim: int) -> None:
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (obs_dim,), np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (ACT_DIM,), np.float32)


def ours(hidden: int, obs_dim: int, device: torch.device, bf16: bool, backward: str = "manual"):
    """A timed function running n gradient steps of our SAC."""
    config = Config(hidden_sizes=(hidden, hidden), batch_size=BATCH, bf16=bf16, backward=backward)
    agent = SAC(obs_dim, -np.ones(ACT_DIM), np.ones(ACT_DIM), config, device)
    buffer = ReplayBuffer(FILL, obs_dim, ACT_DIM, device)
    rng = np.random.default_rng(0)
    obs = rng.normal(size=(FILL + 1, obs_dim)).astype(np.float32)  # one FILL-step episode
    actions, rewards = rng.uniform(-1, 1, (FILL, ACT_DIM)), rng.normal(size=FILL)
    for i in range(FILL):
        buffer.add(obs[i], actions[i], rewards[i], obs[i + 1], False)
    return lambda n: agent.train(buffer, n)


def sb3(hidden: int, obs_dim: int, device: torch.device):
    """A timed function running n gradient steps of Stable-Baselines3's SAC."""
    from stable_baselines3 import SAC as SB3SAC
    from stable_baselines3.common.logger import configure

    model = SB3SAC(
        "MlpPolicy",
        ShapeEnv(obs_dim),
        learning_rate=3e-4,
        buffer_size=FILL,
        learning_starts=0,
        batch_size=BATCH,
        tau=0.005,
        gamma=0.99,
        ent_coef="auto_0.01",
        target_entropy=-15.0,
        policy_kwargs={"net_arch": [hidden, hidden]},
        device=device,
        seed=0,
    )
    model.set_logger(configure(None, []))
    rb, rng = model.replay_buffer, np.random.default_rng(0)
    rb.observations[:] = rng.standard_normal(rb.observations.shape, np.float32)
    rb.next_observations[:] = rng.standard_normal(rb.next_observations.shape, np.float32)
    rb.actions[:] = rng.uniform(-1, 1, rb.actions.shape)
    rb.rewards[:] = rng.normal(size=rb.rewards.shape)
    rb.full = True
    return lambda n: model.train(gradient_steps=n, batch_size=BATCH)


def rate(run, steps: int, device: torch.device) -> float:
    """Gradient steps per second of ``run(steps)``."""
    if device.type == "cuda":
        torch.cuda.synchronize()
    start = time.perf_counter()
    run(steps)
    if device.type == "cuda":
        torch.cuda.synchronize()
    return steps / (time.perf_counter() - start)


def main() -> None:
    """Print one line per network size: update rates, the ratios to SB3 and manual/autograd."""
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--device", default="cuda" if torch.cuda.is_available() else "cpu")
    p.add_argument("--threads", type=int, default=torch.get_num_threads())
    p.add_argument("--case", nargs="+", choices=list(CASES), default=list(CASES))
    p.add_argument("--repeats", type=int, default=15)
    p.add_argument("--seconds", type=float, default=0.3, help="target length of one repeat")
    args = p.parse_args()
    torch.set_num_threads(args.threads)
    device = torch.device(args.device)
    print(f"device {device}, {args.threads} threads, batch {BATCH}, act {ACT_DIM}")
    for case in args.case:
        hidden, obs_dim = CASES[case]
        runs = {
            "ours fp32": ours(hidden, obs_dim, device, bf16=False),
            "ours bf16": ours(hidden, obs_dim, device, bf16=True),
            "ours autograd": ours(hidden, obs_dim, device, bf16=False, backward="autograd"),
            "sb3 fp32": sb3(hidden, obs_dim, device),
        }
        steps = {}
        for name, run in runs.items():  # warm up, then size repeats to about --seconds
            run(3)
            steps[name] = max(3, int(args.seconds * rate(run, 3, device)))
        rates: dict[str, list[float]] = {name: [] for name in runs}
        for _ in range(args.repeats):
            for name, run in runs.items():
                rates[name].append(rate(run, steps[name], device))
        med = {name: statistics.median(r) for name, r in rates.items()}
        base = med["sb3 fp32"]
        print(
            f"{case} (2x{hidden}, obs {obs_dim}): sb3 {base:7.2f} upd/s | "
            f"ours fp32 {med['ours fp32']:7.2f} upd/s ({med['ours fp32'] / base:.2f}x) | "
            f"ours bf16 {med['ours bf16']:7.2f} upd/s ({med['ours bf16'] / base:.2f}x) | "
            f"ours autograd {med['ours autograd']:7.2f} upd/s "
            f"({med['ours autograd'] / base:.2f}x) | "
            f"manual/autograd {med['ours fp32'] / med['ours autograd']:.2f}x"
        )


if __name__ == "__main__":
    main()
