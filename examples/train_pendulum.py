"""Train our SAC on Pendulum-v1 in 10k env steps on a CPU (the ``pendulum`` preset).

    python examples/train_pendulum.py [--out runs/pendulum] [--seed 0]

Then look at runs/pendulum/metrics.csv, success_rate.png, or `tensorboard --logdir runs/pendulum`.
"""

from __future__ import annotations

import argparse
import sys

from resprect_agent.train import main

if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--out", default="runs/pendulum")
    p.add_argument("--seed", default="0")
    args = p.parse_args()
    cli = ["--method", "sac", "--env", "Pendulum-v1", "--preset", "pendulum", "--device", "cpu"]
    sys.exit(main([*cli, "--out", args.out, "--seed", args.seed]))
