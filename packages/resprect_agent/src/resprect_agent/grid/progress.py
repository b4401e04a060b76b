"""What the grid tells its user: one line per trial event, the record of them, the summary.

Every line printed is also appended to ``OUT/events.jsonl``; a trial whose last recorded event
is ``done`` is finished, and a later run of the grid skips it.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

from resprect_agent.grid.trials import Trial
from resprect_agent.grid.worker import Outcome, last_evaluation
from resprect_agent.train import duration_text

STARTS = {
    "fresh": "",
    "resume": "  (resumes from its last checkpoint)",
    "redo": "  (starts again: its folder had no checkpoint)",
}


def _duration_of(seconds: float | None) -> str:
    """A wall time as ``train`` prints one, ``-`` where there is none."""
    return "-" if seconds is None else duration_text(seconds)


def _number(value: float | None, form: str) -> str:
    """``value`` formatted, ``-`` where there is none."""
    return "-" if value is None else format(value, form)


class Progress:
    """Progress lines of one grid and its ``events.jsonl``."""

    def __init__(self, out: Path, logs: Path) -> None:
        self.path = out / "events.jsonl"
        self.logs = logs

    def log_path(self, name: str) -> Path:
        """The file a trial's output goes to (every attempt appended)."""
        return self.logs / f"{name}.log"

    def finished(self, trials: list[Trial]) -> set[str]:
        """The trials recorded as done whose run folder still holds its metrics."""
        last: dict[str, str] = {}
        if self.path.is_file():
            for line in self.path.read_text().splitlines():
                try:
                    event = json.loads(line)
                except ValueError:  # a line cut short by a kill
                    continue
                last[event["trial"]] = event["event"]
        return {
            t.name
            for t in trials
            if last.get(t.name) == "done" and (t.out / "metrics.csv").is_file()
        }

    def _write(self, event: dict[str, Any], text: str) -> None:
        """Print one line and record its event."""
        stamp = time.strftime("%H:%M:%S")
        print(f"{stamp} {event['event']:<10} {event['trial']}{text}", flush=True)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        with self.path.open("a") as f:
            f.write(json.dumps({"time": time.time(), **event}) + "\n")

    def event(self, event: dict[str, Any]) -> None:
        """A start or checkpoint event sent by a trial."""
        if event["event"] == "start":
            self._write(event, STARTS[event["state"]])
        else:
            self._write(
                event,
                f"  step {event['steps']}  success {_number(event['success'], '.2f')}  "
                f"wall {_duration_of(event['wall'])}",
            )

    def ended(self, outcome: Outcome) -> None:
        """A trial that ended: its final evaluation, or why it failed and where its log is."""
        event = {"event": outcome.status, "trial": outcome.name, "steps": outcome.steps,
                 "success": outcome.success, "wall": outcome.wall}  # fmt: skip
        if outcome.status == "done":
            text = (
                f"  step {outcome.steps}  success {_number(outcome.success, '.2f')}  "
                f"wall {_duration_of(outcome.wall)}"
            )
        else:
            event["error"] = outcome.error
            text = f"  {outcome.error}; log: {self.log_path(outcome.name)}"
        self._write(event, text)

    def summary(self, trials: list[Trial], outcomes: dict[str, Outcome]) -> str:
        """The table printed at the end: every trial, its status, steps, success, wall time."""
        rows = [("trial", "status", "steps", "success", "wall")]
        for t in trials:
            outcome = outcomes.get(t.name)
            if outcome is None:  # finished in an earlier run of the grid
                last = last_evaluation(t.out)
                steps, success, wall = last if last else (None, None, None)
                status = "done earlier"
            else:
                steps, success, wall = outcome.steps, outcome.success, outcome.wall
                status = outcome.status
            rows.append(
                (t.name, status, _number(steps, "d"), _number(success, ".2f"), _duration_of(wall))
            )
        widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
        return "\n".join(
            "  ".join(
                c.ljust(w) if i < 2 else c.rjust(w)
                for i, (c, w) in enumerate(zip(r, widths, strict=True))
            )
            for r in rows
        )
