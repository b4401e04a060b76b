"""SAC update rate at 1 and 2 torch threads, 2x256 and 2x2048 networks on the 23-D state (CPU).

    python benchmarks/threads_speed.py [--threads 1 2] [--repeats 15] [--seconds 0.3]

The measurement behind ``torch_threads = 0`` (``resprect_agent.core.sac.resolve_threads``): the
same update as ``benchmarks/sac_speed.py`` ("ours fp32", batch 256, action 15-D), its thread
counts alternating in short repeats so that load on a shared machine hits all alike; prints the
median rate of each and the ratio to the first thread count, with the machine's load average,
which moves these figures, and OMP_NUM_THREADS (exported as 1, it makes 2 threads very slow).
Figures behind the rule, on the project's shared 2-core VM, OMP_NUM_THREADS unset: the other core
idle, 2 threads 1.31x (2x256) and 1.38x (2x2048); the other core busy, 0.26x and 0.58x.
"""

from __future__ import annotations

import argparse
import os
import statistics

import torch
from sac_speed import STATE_DIM, ours, rate

CPU = torch.device("cpu")


def main() -> None:
    """One line per network size: update rate per thread count, ratio to the first count."""
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    p.add_argument("--hidden", type=int, nargs="+", default=[256, 2048])
    p.add_argument("--repeats", type=int, default=15)
    p.add_argument("--seconds", type=float, default=0.3, help="target length of one repeat")
    args = p.parse_args()
    cores = len(os.sched_getaffinity(0))
    omp = os.environ.get("OMP_NUM_THREADS", "unset")
    print(
        f"{cores} cores, load average {os.getloadavg()[0]:.2f}, OMP_NUM_THREADS {omp}, "
        f"batch 256, obs {STATE_DIM}"
    )
    for hidden in args.hidden:
        run = ours(hidden, STATE_DIM, CPU, bf16=False)
        steps = {}
        for n in args.threads:  # warm up, then size repeats to about --seconds
            torch.set_num_threads(n)
            run(3)
            steps[n] = max(3, int(args.seconds * rate(run, 3, CPU)))
        rates: dict[int, list[float]] = {n: [] for n in args.threads}
        for _ in range(args.repeats):
            for n in args.threads:
                torch.set_num_threads(n)
                rates[n].append(rate(run, steps[n], CPU))
        med = {n: statistics.median(r) for n, r in rates.items()}
        first = args.threads[0]
        print(
            f"2x{hidden}: "
            + " | ".join(
                f"{n} thread{'s' * (n > 1)} {med[n]:7.2f} upd/s ({med[n] / med[first]:.2f}x)"
                for n in args.threads
            )
            + f" | load average now {os.getloadavg()[0]:.2f}"
        )


if __name__ == "__main__":
    main()
