"""One trial in a Ray worker: its log file, its torch threads, one call of the CLI's ``train``."""

from __future__ import annotations

import math
import os
import time
import traceback
from collections.abc import Callable
from contextlib import redirect_stderr, redirect_stdout
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from resprect_agent.compare import read_run
from resprect_agent.errors import RunFolderError
from resprect_agent.grid.trials import Trial
from resprect_agent.methods import get_method
from resprect_agent.train import parser, train


@dataclass(frozen=True)
class Outcome:
    """How a trial ended (``done``, ``failed`` or ``skipped``) and its last evaluation."""

    name: str
    status: str
    steps: int | None = None
    success: float | None = None
    wall: float | None = None
    error: str = ""


def last_evaluation(out: Path) -> tuple[int, float, float] | None:
    """(env steps, success rate, wall time) of a run folder's last metrics.csv row."""
    try:
        rows = read_run(out).rows
    except RunFolderError:
        return None
    step = max(rows)
    return step, rows[step]["success_rate"], rows[step]["wall_time"]


def run_trial(
    trial: Trial, cpus: float, log: Path, report: Callable[[dict[str, Any]], None], *needs: Outcome
) -> Outcome:
    """Train ``trial`` (after the trials of ``needs``, passed in by Ray once they ended), its
    output in ``log``; ``report`` sends its start and checkpoint events to the grid."""
    missing = [n.name for n in needs if n.status != "done"]
    if missing:
        return Outcome(trial.name, "skipped", error=f"its base trial {missing[0]} did not finish")
    # the training CLI's thread rule (core.sac.resolve_threads) caps a run at OMP_NUM_THREADS
    os.environ["OMP_NUM_THREADS"] = str(max(1, math.floor(cpus)))
    argv = trial.argv()
    report({"event": "start", "trial": trial.name, "state": trial.state()})

    def checkpoint(step: int, wall: float) -> None:
        """A progress event: the checkpoint's step, the last evaluation's success."""
        last = last_evaluation(trial.out)
        success = None if last is None else last[1]
        report({"event": "checkpoint", "trial": trial.name, "steps": step, "success": success,
                "wall": wall})  # fmt: skip

    log.parent.mkdir(parents=True, exist_ok=True)
    began = time.perf_counter()
    with log.open("a") as f, redirect_stdout(f), redirect_stderr(f):
        print(f"--- {time.strftime('%Y-%m-%d %H:%M:%S')} python -m resprect_agent.train "
              + " ".join(argv), flush=True)  # fmt: skip
        try:
            train(parser().parse_args(argv), on_checkpoint=checkpoint)
        except (Exception, SystemExit) as err:  # argparse exits; any error fails this trial only
            traceback.print_exc()
            first = f"{type(err).__name__}: {err}".splitlines()[0]
            return Outcome(trial.name, "failed", error=first)
    last = last_evaluation(trial.out)
    if last is None:
        return Outcome(trial.name, "failed", error="the run wrote no evaluation")
    steps, success, wall = last
    if not get_method(trial.method).trains:  # its metrics row has no wall time of its own
        wall = time.perf_counter() - began
    return Outcome(trial.name, "done", steps, success, wall)
