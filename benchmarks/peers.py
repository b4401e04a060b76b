"""Our agents beside their peers' libraries, in one run on this machine.

    python benchmarks/peers.py [--adroit-steps 5000] [--icub-steps 8192] [--out runs/peers]

(a) Our SAC against Stable-Baselines3's SAC on gymnasium-robotics' ``AdroitHandDoor-v1`` (the
    ``robotics`` and ``bench`` extras), both with the ``cpu`` preset's settings (2x256 networks,
    batch 256, 10 gradient steps every 10 env steps from step 0, alpha from 0.01 with target
    entropy -15, a 100k buffer) on one torch thread, compared at equal env steps (the end of both
    runs) and at equal wall time (the last evaluation of each within the faster run's time).
(b) rsl_rl's PPO (``--method ppo``, the ``ppo`` extra) against our SAC on ``ICubGrasp-v0``
    (``--obj``) at equal env steps, both at the ``cpu`` preset (PPO: 8 async envs x 64 steps a
    rollout, ``--sync`` for all 8 in one process; ``--icub-steps`` is rounded up to a whole
    number of rollouts per evaluation).

Every evaluation is ``core.evaluate`` on the same seeds (10000+, deterministic policies, the
preset's episodes), ``--evals`` of them a run (ICubGrasp-v0: 2); a run's wall time counts its
evaluations, as the training CLI's ``wall_time`` does. Ours run as ``python -m
resprect_agent.train`` subprocesses, SB3 in this process. Prints a table, writes ``peers.png``
(evaluation return against env steps and wall time) and ``peers.md`` (the table) to ``--out``.
"""

from __future__ import annotations

import argparse
import csv
import os
import subprocess
import sys
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import torch
from resprect_agent.config import PRESETS
from resprect_agent.core.evaluate import evaluate
from resprect_agent.env_factory import EnvSpec, make_env
from sb3_peer import sb3_sac_kwargs

CPU = PRESETS["cpu"]
ADROIT = "AdroitHandDoor-v1"
Row = dict[str, float]  # timesteps, mean_return, success_rate, wall_time (metrics.csv's names)


def ours(method: str, env: list[str], steps: int, every: int, out: Path) -> list[Row]:
    """The evaluation rows of one run of the training CLI (a subprocess)."""
    argv = [
        sys.executable, "-m", "resprect_agent.train", "--method", method, *env,
        "--preset", "cpu", "--out", str(out), "--overwrite", "--no-progress", "--device", "cpu",
        "--seed", "0", "--total-timesteps", str(steps), "--set", f"eval_every={every}",
        "--set", f"checkpoint_every={steps}", "--set", "torch_threads=1",
    ]  # fmt: skip
    log = out.parent / f"{out.name}.log"
    with log.open("w") as f:
        if subprocess.run(argv, stdout=f, stderr=subprocess.STDOUT).returncode != 0:
            raise SystemExit(f"{method} on {env} failed; its output is in {log}")
    with (out / "metrics.csv").open() as f:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]


def sb3(steps: int, every: int) -> list[Row]:
    """The evaluation rows of Stable-Baselines3's SAC on the Adroit door, same settings."""
    from stable_baselines3 import SAC
    from stable_baselines3.common.callbacks import BaseCallback

    spec = EnvSpec(id=ADROIT)
    eval_env, rows = make_env(spec), []

    class Evaluations(BaseCallback):
        """``core.evaluate`` every ``every`` env steps, timed from the start of training."""

        def _on_training_start(self) -> None:
            self.start = time.perf_counter()

        def _on_step(self) -> bool:
            if self.num_timesteps % every == 0:
                policy = lambda obs: self.model.predict(obs, deterministic=True)[0]  # noqa: E731
                result = evaluate(eval_env, policy, CPU.eval_episodes, CPU.eval_seed)
                rows.append(
                    {
                        "timesteps": self.num_timesteps,
                        "mean_return": result.mean_return,
                        "success_rate": result.success_rate,
                        "wall_time": time.perf_counter() - self.start,
                    }
                )
            return True

    model = SAC("MlpPolicy", make_env(spec), **sb3_sac_kwargs())
    model.learn(steps, callback=Evaluations())
    return rows


def at_wall_time(rows: list[Row], seconds: float) -> Row:
    """The last evaluation done within ``seconds`` of training (the first where none was)."""
    within = [r for r in rows if r["wall_time"] <= seconds]
    return within[-1] if within else rows[0]


def table(lines: list[tuple[str, str, Row]]) -> str:
    """A markdown table of (comparison, agent, evaluation row)."""
    head = "| comparison | agent | env steps | wall time | steps/s | eval return | eval success |"
    out = [head, "| --- | --- | --- | --- | --- | --- | --- |"]
    for what, agent, r in lines:
        rate = r["timesteps"] / r["wall_time"]
        out.append(
            f"| {what} | {agent} | {r['timesteps']:,.0f} | {r['wall_time']:.0f} s | {rate:.0f} "
            f"| {r['mean_return']:.2f} | {r['success_rate']:.2f} |"
        )
    return "\n".join(out)


def plot(curves: dict[str, dict[str, list[Row]]], path: Path) -> None:
    """peers.png: evaluation return against env steps (and, for the Adroit door, wall time)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colours = {"our SAC": "C0", "SB3 SAC": "C1", "rsl_rl PPO": "C2"}
    fig, axes = plt.subplots(1, 3, figsize=(15, 4))
    panels = [(ADROIT, "timesteps"), (ADROIT, "wall_time"), ("ICubGrasp-v0", "timesteps")]
    for ax, (env, x) in zip(axes, panels, strict=True):
        for agent, rows in curves[env].items():
            xs, ys = [r[x] for r in rows], [r["mean_return"] for r in rows]
            ax.plot(xs, ys, "o-", color=colours[agent], label=agent)
        ax.set(
            title=env,
            xlabel="env steps" if x == "timesteps" else "wall time (s)",
            ylabel="evaluation return",
        )
        ax.grid(alpha=0.3)
        ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main() -> None:
    """Run (a) and (b), print the table, write peers.png and peers.md."""
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--adroit-steps", type=int, default=5000, help="env steps of each Adroit run")
    p.add_argument("--icub-steps", type=int, default=8192, help="env steps of each ICub run")
    p.add_argument("--evals", type=int, default=5, help="evaluations of each Adroit run")
    p.add_argument("--obj", default="mustard_bottle", help="the ICubGrasp-v0 object")
    p.add_argument("--sync", action="store_true", help="PPO's envs in one process (busy CPUs)")
    p.add_argument("--out", type=Path, default=Path("runs/peers"))
    args = p.parse_args()
    try:
        import gymnasium_robotics  # noqa: F401
        import rsl_rl  # noqa: F401
        import stable_baselines3  # noqa: F401
    except ImportError as err:
        raise SystemExit(f"needs {err.name}: pip install -e '.[bench,ppo,robotics]'") from None
    torch.set_num_threads(1)
    args.out.mkdir(parents=True, exist_ok=True)
    every = args.adroit_steps // args.evals
    steps = every * args.evals
    rollout = CPU.ppo_num_envs * CPU.ppo_steps_per_env
    icub_every = -(-args.icub_steps // (2 * rollout)) * rollout
    icub = ["--obj", args.obj]
    curves = {
        "ICubGrasp-v0": {
            "rsl_rl PPO": ours(
                "ppo",
                [*icub, "--set", f"ppo_vectorization={'sync' if args.sync else 'async'}"],
                2 * icub_every,
                icub_every,
                args.out / "icub-ppo",
            ),
            "our SAC": ours("sac", icub, 2 * icub_every, icub_every, args.out / "icub-sac"),
        },
        ADROIT: {
            "our SAC": ours("sac", ["--env", ADROIT], steps, every, args.out / "adroit-sac"),
            "SB3 SAC": sb3(steps, every),
        },
    }
    door, grasp = curves[ADROIT], curves["ICubGrasp-v0"]
    wall = min(rows[-1]["wall_time"] for rows in door.values())
    lines = [(f"{ADROIT}, equal env steps", a, rows[-1]) for a, rows in door.items()]
    lines += [(f"{ADROIT}, equal wall time ({wall:.0f} s)", a, at_wall_time(rows, wall))
              for a, rows in door.items()]  # fmt: skip
    lines += [(f"ICubGrasp-v0 ({args.obj}), equal env steps", a, rows[-1])
              for a, rows in grasp.items()]  # fmt: skip
    text = table(lines)
    print(text)
    (args.out / "peers.md").write_text(text + "\n")
    plot(curves, args.out / "peers.png")
    print(f"wrote {args.out / 'peers.png'} and {args.out / 'peers.md'}")


if __name__ == "__main__":
    main()
