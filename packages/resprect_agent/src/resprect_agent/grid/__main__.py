"""Run an experiment grid on Ray, then write its paper-shaped report.

    python -m resprect_agent.grid GRID.toml [--address ADDRESS] [--num-cpus N] [--plan]

Each trial is one call of the training CLI's ``train``, writing its run folder under
OUT/runs/ (OUT: the grid file's ``out``); a trial needing a base policy runs after the trial
that trains it. Ctrl-C or a kill stops the grid; the same command again skips the finished
trials and resumes the others from their last checkpoint. Exit status: 0 when every trial
finished, 1 when one failed, 2 for a bad grid file, 130 when stopped.
"""

from __future__ import annotations

import argparse
import importlib.util
import math
import sys
from pathlib import Path

from filelock import FileLock, Timeout

from resprect_agent.compare import read_run, report
from resprect_agent.errors import ResprectError
from resprect_agent.grid.estimate import estimate_line, local_cores
from resprect_agent.grid.progress import Progress
from resprect_agent.grid.spec import KEYS, GridSpec, load_grid
from resprect_agent.grid.trials import Trial, expand

NO_RAY = (
    "error: the grid runs on Ray, which is not installed; "
    "pip install -e \".[grid]\" (or pip install 'ray[client]>=2.40')"
)


def parser() -> argparse.ArgumentParser:
    """The command line of ``python -m resprect_agent.grid``."""
    p = argparse.ArgumentParser(
        prog="python -m resprect_agent.grid",
        description=__doc__.split("\n")[0],
        epilog="grid file keys:\n" + "\n".join(f"  {k}: {v}" for k, v in KEYS.items()),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("grid", type=Path, help="grid file (TOML), e.g. examples/grids/smoke.toml")
    p.add_argument(
        "--address",
        help="an existing Ray cluster (ray://HEAD:10001, HEAD:6379 or auto; default "
        "$RAY_ADDRESS, else a local Ray on this machine)",
    )
    p.add_argument("--num-cpus", type=int, help="CPUs of the local Ray (default: all cores)")
    p.add_argument("--plan", action="store_true", help="print the trials and estimate, run none")
    return p


def write_report(spec: GridSpec, trials: list[Trial]) -> None:
    """The paper-shaped report of the grid's trials that have evaluations, in OUT/report/."""
    runs = [read_run(t.out) for t in trials if t.in_report and (t.out / "metrics.csv").is_file()]
    if runs:
        out = spec.out / "report"
        print(report(runs, out, "success_rate", spec.reach, spec.reference))
        print(f"wrote {out}/ (success_rate.png, success_rate.svg, curves.csv, steps_to_level.csv)")


def run_grid(spec: GridSpec, args: argparse.Namespace) -> int:
    """Run the grid's unfinished trials, print the summary and the report; the exit status."""
    trials = expand(spec)
    progress = Progress(spec.out, spec.out / "logs")
    done = progress.finished(trials)
    todo = [t for t in trials if t.name not in done]
    print(f"grid {spec.path}: {len(trials)} trials, {len(done)} finished earlier; in {spec.out}")
    if args.plan:
        for t in todo:
            print(f"  {t.name}: python -m resprect_agent.train {' '.join(t.argv())}")
        slots = math.floor((args.num_cpus or local_cores()) / spec.cpus)
        print(estimate_line(todo, slots, spec.gpus))
        return 0
    if importlib.util.find_spec("ray") is None:
        print(NO_RAY, file=sys.stderr)
        return 2
    from resprect_agent.grid import engine

    spec.out.mkdir(parents=True, exist_ok=True)
    try:
        lock = FileLock(spec.out / ".grid.lock").acquire(timeout=0)
    except Timeout:
        print(f"error: another grid is running in {spec.out}", file=sys.stderr)
        return 2
    with lock:
        try:
            where = engine.connect(args.address, args.num_cpus)
            engine.check_resources(spec.cpus, spec.gpus)
            print(estimate_line(todo, engine.slots(spec.cpus), spec.gpus), flush=True)
            print(f"running on {where}", flush=True)
            outcomes = engine.run(todo, spec.cpus, spec.gpus, progress)
        except KeyboardInterrupt:
            print(f"stopped: run the same command again to resume ({spec.path})", file=sys.stderr)
            return 130
        finally:
            engine.disconnect()
    print(progress.summary(trials, outcomes))
    write_report(spec, trials)
    failed = [o for o in outcomes.values() if o.status != "done"]
    for o in failed:
        print(f"{o.status}: {o.name}: {o.error}; log: {progress.log_path(o.name)}")
    return 1 if failed else 0


def main(argv: list[str] | None = None) -> int:
    """Entry point; a bad grid file exits with status 2 and one line on stderr."""
    args = parser().parse_args(argv)
    try:
        return run_grid(load_grid(args.grid), args)
    except ResprectError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
