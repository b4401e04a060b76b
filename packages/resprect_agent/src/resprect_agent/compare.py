"""Compare training runs: a metric against env steps, mean and spread over seeds, as a PNG.

    python -m resprect_agent.compare runs/resprect-mustard_bottle-* runs/gpayn-mustard_bottle-* \
        [--out comparison.png] [--metric success_rate] [--reach 0.5]

Runs are grouped by method and object, as their config.json says. A group's curve is the mean
over its runs at the evaluation steps they all have, its band their minimum to maximum. The
table printed beside it gives each group's final value (mean and standard deviation over its
runs) and the first evaluation step at which the group's mean reaches ``--reach``: the paper's
measure of how much faster RESPRECT learns.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
import statistics
import sys
from dataclasses import dataclass
from pathlib import Path

from asset_convert.atomic import write_bytes

from resprect_agent.core.metrics import COLUMNS
from resprect_agent.errors import ResprectError, RunFolderError

METRICS = tuple(c for c in COLUMNS if c not in ("timesteps", "wall_time"))


@dataclass(frozen=True)
class Run:
    """One training run folder: its group label and its evaluations."""

    path: Path
    method: str
    obj: str
    rows: dict[int, dict[str, float]]  # timesteps -> metrics.csv row


@dataclass(frozen=True)
class Group:
    """The runs of one method on one object, aligned on the evaluation steps they share."""

    label: str
    runs: list[Run]
    steps: list[int]

    def values(self, metric: str) -> list[list[float]]:
        """values[i][j]: run j's metric at ``steps[i]``."""
        return [[r.rows[s][metric] for r in self.runs] for s in self.steps]

    def first_reaching(self, metric: str, level: float) -> int | None:
        """The first step where the mean over runs is at least ``level`` (None: never)."""
        for step, vals in zip(self.steps, self.values(metric), strict=True):
            if statistics.fmean(vals) >= level:
                return step
        return None


def read_run(path: Path) -> Run:
    """A run folder written by ``python -m resprect_agent.train``."""
    for name in ("config.json", "metrics.csv"):
        if not (path / name).is_file():
            raise RunFolderError(f"{path}: no {name}; give folders written by resprect_agent.train")
    try:
        config = json.loads((path / "config.json").read_text())
        method, env = config["method"], config.get("env", {})
    except (ValueError, KeyError, TypeError) as err:
        raise RunFolderError(f"{path}/config.json is not a run's config ({err!r})") from None
    try:
        with (path / "metrics.csv").open() as f:
            rows = {
                int(r["timesteps"]): {k: float(v) for k, v in r.items()} for r in csv.DictReader(f)
            }
    except (ValueError, KeyError, TypeError) as err:
        raise RunFolderError(
            f"{path}/metrics.csv is not a metrics table of resprect_agent.train ({err!r})"
        ) from None
    if not rows:
        raise RunFolderError(f"{path}: metrics.csv has no evaluation yet")
    return Run(path, method, env.get("obj") or env.get("id", "?"), rows)


def group_runs(runs: list[Run]) -> list[Group]:
    """Runs grouped by (method, object), in the order first given; labels name the object
    only when the runs cover several."""
    several = len({r.obj for r in runs}) > 1
    keys = list(dict.fromkeys((r.method, r.obj) for r in runs))
    groups = []
    for method, obj in keys:
        members = [r for r in runs if (r.method, r.obj) == (method, obj)]
        steps = sorted(set.intersection(*(set(r.rows) for r in members)))
        groups.append(Group(f"{method} ({obj})" if several else method, members, steps))
    return groups


def table(groups: list[Group], metric: str, reach: float) -> str:
    """One line per group: runs, final step, final mean +- std, first step reaching ``reach``."""
    width = max(len(g.label) for g in groups)
    head = f"final {metric}"
    lines = [f"{'group':<{width}}  runs  final step  {head:<15}  reaches {reach:g} at"]
    for g in groups:
        final = g.values(metric)[-1]
        std = statistics.stdev(final) if len(final) > 1 else 0.0
        hit = g.first_reaching(metric, reach)
        lines.append(
            f"{g.label:<{width}}  {len(g.runs):4d}  {g.steps[-1]:10d}  "
            f"{f'{statistics.fmean(final):.3f} +- {std:.3f}':<{max(15, len(head))}}  "
            f"{'never' if hit is None else hit}"
        )
    return "\n".join(lines)


def plot(groups: list[Group], metric: str, out: Path) -> None:
    """Mean curve and min-max band per group, written atomically as a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for g in groups:
        vals = g.values(metric)
        runs = f"{len(g.runs)} run{'s' if len(g.runs) > 1 else ''}"
        if g.steps == [0]:  # evaluation-only methods (pretrained, demonstrations): a level
            ax.axhline(statistics.fmean(vals[0]), ls="--", label=f"{g.label} ({runs}, fixed)")
            continue
        line = ax.plot(g.steps, [statistics.fmean(v) for v in vals], "o-", ms=3)[0]
        lo, hi = [min(v) for v in vals], [max(v) for v in vals]
        ax.fill_between(g.steps, lo, hi, color=line.get_color(), alpha=0.2, lw=0)
        line.set_label(f"{g.label} ({runs})")
    ax.set(xlabel="env steps", ylabel=metric.replace("_", " "))
    if "success" in metric:
        ax.set_ylim(-0.05, 1.05)
    ax.legend()
    ax.grid(alpha=0.3)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    plt.close(fig)
    write_bytes(out, buf.getvalue())


class HelpFormatter(argparse.RawDescriptionHelpFormatter, argparse.ArgumentDefaultsHelpFormatter):
    """The module docstring as written, and each option's default."""


def main(argv: list[str] | None = None) -> int:
    """Entry point; bad input exits with status 2 and one line on stderr."""
    p = argparse.ArgumentParser(
        prog="python -m resprect_agent.compare",
        description=__doc__.split("\n\n")[0],
        formatter_class=HelpFormatter,
        epilog=__doc__.split("\n\n", 2)[2],
    )
    p.add_argument("runs", nargs="+", type=Path, help="run folders (each with metrics.csv)")
    p.add_argument("--out", type=Path, default=Path("comparison.png"), help="PNG to write")
    p.add_argument("--metric", choices=METRICS, default="success_rate")
    p.add_argument("--reach", type=float, default=0.5, help="level for the 'reaches' column")
    args = p.parse_args(argv)
    if not math.isfinite(args.reach):
        p.error(f"--reach is {args.reach}; give a finite level such as 0.5")
    try:
        groups = group_runs([read_run(path) for path in args.runs])
        for g in groups:
            if not g.steps:
                raise RunFolderError(f"the runs of {g.label} share no evaluation step")
    except ResprectError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    args.out.parent.mkdir(parents=True, exist_ok=True)
    plot(groups, args.metric, args.out)
    print(table(groups, args.metric, args.reach))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
