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
from typing import Any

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
    planner: str = "superquadrics"  # the config's grasp_planner: a row of the report's panels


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
        planner = config.get("grasp_planner", "superquadrics")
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
    return Run(path, method, env.get("obj") or env.get("id", "?"), rows, planner)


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


def _draw(ax: Any, groups: list[Group], metric: str, colors: dict[str, str] | None = None) -> None:
    """Mean curve and min-max band per group on ``ax`` (evaluation-only groups: a level),
    coloured by ``colors[label]`` where given."""
    for g in groups:
        vals = g.values(metric)
        runs = f"{len(g.runs)} run{'s' if len(g.runs) > 1 else ''}"
        color = (colors or {}).get(g.label)
        if g.steps == [0]:  # evaluation-only methods (pretrained, demonstrations): a level
            mean = statistics.fmean(vals[0])
            ax.axhline(mean, ls="--", color=color, label=f"{g.label} ({runs}, fixed)")
            continue
        line = ax.plot(g.steps, [statistics.fmean(v) for v in vals], "o-", ms=3, color=color)[0]
        lo, hi = [min(v) for v in vals], [max(v) for v in vals]
        ax.fill_between(g.steps, lo, hi, color=line.get_color(), alpha=0.2, lw=0)
        line.set_label(f"{g.label} ({runs})")
    if "success" in metric:
        ax.set_ylim(-0.05, 1.05)
    ax.xaxis.set_major_formatter(_thousands)  # "300k": six-digit labels overlap in narrow panels
    ax.grid(alpha=0.3)


def _thousands(steps: float, _position: int) -> str:
    """A tick label of env steps in thousands ("0", "50k", "1500k")."""
    return f"{steps / 1000:g}k" if steps else "0"


def _save(fig: Any, out: Path) -> None:
    """Write a matplotlib figure atomically as a PNG and close it."""
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    plt.close(fig)
    write_bytes(out, buf.getvalue())


def _pyplot() -> Any:
    """matplotlib's pyplot on the file-only Agg backend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot(groups: list[Group], metric: str, out: Path) -> None:
    """Mean curve and min-max band per group, written atomically as a PNG."""
    fig, ax = _pyplot().subplots(figsize=(7, 4.5))
    _draw(ax, groups, metric)
    ax.set(xlabel="env steps", ylabel=metric.replace("_", " "))
    ax.legend()
    _save(fig, out)


def panels(runs: list[Run]) -> dict[tuple[str, str], list[Group]]:
    """The runs of each (planner, object), grouped by method: the report's panels, in the order
    first given."""
    keys = list(dict.fromkeys((r.planner, r.obj) for r in runs))
    return {k: group_runs([r for r in runs if (r.planner, r.obj) == k]) for k in keys}


def figure(cells: dict[tuple[str, str], list[Group]], metric: str, out: Path) -> None:
    """The paper-shaped figure: one panel per object (columns) and planner (rows), one line per
    method (the same colour in every panel), as ``out`` (PNG) and its SVG twin."""
    plt = _pyplot()
    planners = list(dict.fromkeys(p for p, _ in cells))
    objects = list(dict.fromkeys(o for _, o in cells))
    methods = list(dict.fromkeys(g.label for groups in cells.values() for g in groups))
    palette = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    colors = {m: palette[i % len(palette)] for i, m in enumerate(methods)}
    width = max(6.0, 3.6 * len(objects))
    ncol = min(len(methods), int(width // 1.5))  # legend entries per row, ~1.5 inch each
    legend = 0.3 * math.ceil(len(methods) / ncol) + 0.2  # inches below the panels
    fig, axes = plt.subplots(
        len(planners), len(objects), figsize=(width, 2.8 * len(planners) + legend),
        squeeze=False, sharex=True, sharey=True,
    )  # fmt: skip
    for (planner, obj), groups in cells.items():
        ax = axes[planners.index(planner)][objects.index(obj)]
        _draw(ax, groups, metric, colors)
        ax.set_title(f"{obj} ({planner})", fontsize=9)
    for ax in axes[-1]:
        ax.set_xlabel("env steps")
    for ax in axes[:, 0]:
        ax.set_ylabel(metric.replace("_", " "))
    fixed = {g.label for groups in cells.values() for g in groups if g.steps == [0]}
    handles = [
        plt.Line2D([], [], color=colors[m], **({"ls": "--"} if m in fixed else {"marker": "o"}))
        for m in methods
    ]
    fig.legend(handles, methods, loc="lower center", ncol=ncol, frameon=False)
    fig.tight_layout(rect=(0, legend / fig.get_figheight(), 1, 1))
    buf = io.BytesIO()
    fig.savefig(buf, format="svg")
    write_bytes(out.with_suffix(".svg"), buf.getvalue())
    _save(fig, out)


def curves_csv(cells: dict[tuple[str, str], list[Group]], metric: str) -> str:
    """The figure's curves as CSV: planner, object, method, runs, timesteps, mean, min, max."""
    buf = io.StringIO()
    out = csv.writer(buf)
    out.writerow(["planner", "object", "method", "runs", "timesteps", "mean", "min", "max"])
    for (planner, obj), groups in cells.items():
        for g in groups:
            for step, vals in zip(g.steps, g.values(metric), strict=True):
                out.writerow([planner, obj, g.label, len(g.runs), step, statistics.fmean(vals),
                              min(vals), max(vals)])  # fmt: skip
    return buf.getvalue()


def steps_to_level(
    cells: dict[tuple[str, str], list[Group]], metric: str, reach: float, reference: str
) -> list[list[str]]:
    """Per panel and method: runs, final mean, the first step whose mean reaches ``reach``,
    and the speed-up over ``reference`` (its steps divided by the method's); then the same
    against the reference's own final mean (the paper's claim: RESPRECT reaches G-PAYN's final
    success in fewer steps), the reference's steps being the first at which it reached that
    level. Evaluation-only methods are a level (``fixed``), ``never`` where the level is not
    reached; a reference whose final mean is 0 sets no level (``-``); ``inf``: a method at the
    level at step 0."""
    rows = [["planner", "object", "method", "runs", f"final {metric}", f"reaches {reach:g} at",
             f"speed-up vs {reference}", f"reaches {reference}'s final at",
             f"speed-up to {reference}'s final"]]  # fmt: skip
    for (planner, obj), groups in cells.items():
        ref = next((g for g in groups if g.label == reference and g.steps != [0]), None)
        ref_hit = None if ref is None else ref.first_reaching(metric, reach)
        level = None if ref is None else statistics.fmean(ref.values(metric)[-1])
        ref_own = ref.first_reaching(metric, level) if ref is not None and level else None
        for g in groups:
            final = f"{statistics.fmean(g.values(metric)[-1]):.3f}"
            row = [planner, obj, g.label, str(len(g.runs)), final]
            for target, ref_steps in ((reach, ref_hit), (level if ref_own else None, ref_own)):
                if g.steps == [0]:
                    row += ["fixed", "-"]
                elif target is None:
                    row += ["-", "-"]
                else:
                    hit = g.first_reaching(metric, target)
                    row += ["never" if hit is None else str(hit), _speed_up(ref_steps, hit)]
            rows.append(row)
    return rows


def _speed_up(ref_steps: int | None, steps: int | None) -> str:
    """The reference's steps over the method's; ``inf`` for a method at the level from its
    step-0 evaluation (its start: a base's policy) where the reference needed training."""
    if steps is None or not ref_steps:
        return "-"
    return "inf" if steps == 0 else f"{ref_steps / steps:.2f}x"


def report(runs: list[Run], out: Path, metric: str, reach: float, reference: str) -> str:
    """The paper-shaped report in folder ``out``: ``METRIC.png`` and ``.svg``, ``curves.csv``
    and ``steps_to_level.csv``; returns the steps-to-level table as text."""
    cells = panels(runs)
    for groups in cells.values():
        for g in groups:
            if not g.steps:
                raise RunFolderError(f"the runs of {g.label} share no evaluation step")
    out.mkdir(parents=True, exist_ok=True)
    figure(cells, metric, out / f"{metric}.png")
    write_bytes(out / "curves.csv", curves_csv(cells, metric).encode())
    rows = steps_to_level(cells, metric, reach, reference)
    buf = io.StringIO()
    csv.writer(buf).writerows(rows)
    write_bytes(out / "steps_to_level.csv", buf.getvalue().encode())
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    return "\n".join(
        "  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip() for r in rows
    )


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
    p.add_argument(
        "--report",
        type=Path,
        help="also write the paper-shaped report to this folder: one panel per object and "
        "planner (PNG, SVG), curves.csv, steps_to_level.csv",
    )
    p.add_argument(
        "--reference", default="gpayn", help="method the report's speed-up is measured against"
    )
    args = p.parse_args(argv)
    if not math.isfinite(args.reach):
        p.error(f"--reach is {args.reach}; give a finite level such as 0.5")
    try:
        runs = [read_run(path) for path in args.runs]
        groups = group_runs(runs)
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
    if args.report is not None:
        print(report(runs, args.report, args.metric, args.reach, args.reference))
        print(f"wrote {args.report}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
