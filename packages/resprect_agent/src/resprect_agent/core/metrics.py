"""What a run writes while it trains: metrics.csv, TensorBoard events and success_rate.png."""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path
from typing import Any

from asset_convert.atomic import write_bytes
from icub_grasp_env.envs.termination import TERMINATIONS

from resprect_agent.core.evaluate import TERMINATED, TIME_LIMIT, EvalResult

COLUMNS = (
    "timesteps",
    "success_rate",
    "mean_return",
    "episode_length",
    "wall_time",
    "train_success_rate",
)
ENDS = (*TERMINATIONS, TIME_LIMIT, TERMINATED)
END_COLUMNS = tuple(f"end_{end}" for end in ENDS)
"""metrics.csv columns after COLUMNS: the share of the evaluation episodes that ended each way
(ICubGrasp-v0's terminations, the step limit, another env's unnamed termination)."""


class MetricsLog:
    """One metrics.csv row and one plot refresh per evaluation; TensorBoard scalars on the way."""

    def __init__(
        self, out_dir: Path, hparams: dict[str, Any], resume_step: int | None = None
    ) -> None:
        from torch.utils.tensorboard import SummaryWriter

        self.out_dir = Path(out_dir)
        self.out_dir.mkdir(parents=True, exist_ok=True)
        self.csv_path = self.out_dir / "metrics.csv"
        self.rows: list[dict[str, float]] = []
        if resume_step is not None and self.csv_path.is_file():
            with self.csv_path.open() as f:  # rows written after the checkpoint are dropped
                self.rows = [
                    {k: int(v) if k == "timesteps" else float(v) for k, v in row.items() if v}
                    for row in csv.DictReader(f)
                    if int(row["timesteps"]) <= resume_step
                ]
        self.writer = SummaryWriter(str(self.out_dir / "tensorboard"), purge_step=resume_step)
        if resume_step is None:
            table = "\n".join(f"|{k}|{v}|" for k, v in hparams.items())
            self.writer.add_text("hyperparameters", f"|param|value|\n|-|-|\n{table}")

    def scalars(self, step: int, group: str, values: dict[str, float]) -> None:
        """TensorBoard scalars under ``group/`` (charts, losses, eval)."""
        for key, value in values.items():
            if not math.isnan(value):
                self.writer.add_scalar(f"{group}/{key}", value, step)

    def evaluation(
        self, step: int, result: EvalResult, wall_time: float, train_success: float
    ) -> None:
        """Record one evaluation in the csv, TensorBoard and the plot."""
        row = {
            "timesteps": step,
            "success_rate": result.success_rate,
            "mean_return": result.mean_return,
            "episode_length": result.mean_length,
            "wall_time": wall_time,
            "train_success_rate": train_success,
        }
        self.scalars(step, "eval", {k: v for k, v in row.items() if k != "timesteps"})
        self.ends(step, "eval", result.ends)
        row.update({f"end_{end}": result.ends.get(end, 0.0) for end in ENDS})
        self.rows.append(row)
        self.writer.flush()
        buf = io.StringIO()
        out = csv.DictWriter(buf, fieldnames=COLUMNS + END_COLUMNS)
        out.writeheader()
        out.writerows(self.rows)
        write_bytes(self.csv_path, buf.getvalue().encode())
        self._plot()

    def ends(self, step: int, group: str, shares: dict[str, float]) -> None:
        """TensorBoard scalars ``group/end_<end>``: how recent episodes ended."""
        self.scalars(step, group, {f"end_{end}": share for end, share in shares.items()})

    def _plot(self) -> None:
        """success_rate.png: evaluation and training success against env steps."""
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        steps = [r["timesteps"] for r in self.rows]
        fig, ax = plt.subplots(figsize=(6, 4))
        ax.plot(steps, [r["success_rate"] for r in self.rows], "o-", label="evaluation")
        ax.plot(
            steps,
            [r["train_success_rate"] for r in self.rows],
            "s--",
            label="training (recent episodes)",
        )
        ax.set(xlabel="env steps", ylabel="success rate", ylim=(-0.05, 1.05))
        ax.legend()
        ax.grid(alpha=0.3)
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=100)
        plt.close(fig)
        write_bytes(self.out_dir / "success_rate.png", buf.getvalue())

    def close(self) -> None:
        """Flush and close the TensorBoard writer."""
        self.writer.close()
