"""Ray core as the grid's engine: one task per trial, a base trial as a task dependency.

A local Ray sized to this machine's cores by default; ``address`` (or ``RAY_ADDRESS``) joins an
existing cluster, whose nodes must all see the grid's folder at the same path (shared storage)
and have this package installed. Stopping the driver (Ctrl-C, a kill) stops every trial with it:
a local Ray is shut down, a cluster kills the tasks of a driver that left.
"""

from __future__ import annotations

import logging
import math
import os
import signal
from pathlib import Path
from typing import Any

import ray

from resprect_agent.errors import GridError
from resprect_agent.grid.estimate import local_cores
from resprect_agent.grid.progress import Progress
from resprect_agent.grid.trials import Trial
from resprect_agent.grid.worker import Outcome, run_trial

POLL_S = 1.0  # seconds between two looks at the trials' events


def connect(address: str | None, num_cpus: int | None) -> str:
    """Join the cluster at ``address`` (else ``$RAY_ADDRESS``), or start a local Ray of
    ``num_cpus`` CPUs (default: the cores this process may use); a line saying which."""
    address = address or os.environ.get("RAY_ADDRESS") or None
    quiet = {"log_to_driver": False, "logging_level": logging.WARNING}
    if address:
        try:
            ray.init(address=address, **quiet)
        except ConnectionError as err:
            raise GridError(f"cannot reach the Ray cluster at {address}: {err}") from None
        where = f"Ray cluster at {address}"
    else:
        cores = num_cpus or local_cores()
        ray.init("local", num_cpus=cores, include_dashboard=False, **quiet)  # a new one
        where = f"local Ray with {cores} CPUs"
    signal.signal(signal.SIGTERM, signal.default_int_handler)  # after Ray's: a kill is a Ctrl-C
    return where


def check_resources(cpus: float, gpus: float) -> None:
    """A trial's cpus and gpus fit on one node of the cluster, or a one-line ``GridError``."""
    nodes = [n["Resources"] for n in ray.nodes() if n["Alive"]]
    for key, want, name in (("CPU", cpus, "cpus"), ("GPU", gpus, "gpus")):
        most = max((n.get(key, 0.0) for n in nodes), default=0.0)
        if want > most:
            raise GridError(
                f"resources.{name} = {want:g}: no node of the Ray cluster has that many "
                f"(the most: {most:g})"
            )


def slots(cpus: float) -> int:
    """How many trials of ``cpus`` the cluster runs at once."""
    return sum(math.floor(n["Resources"].get("CPU", 0.0) / cpus) for n in ray.nodes() if n["Alive"])


def disconnect() -> None:
    """Leave the cluster (a local Ray stops, and every trial with it)."""
    ray.shutdown()


@ray.remote(num_cpus=0)
class Board:
    """The trials' start and checkpoint events, kept until the driver takes them."""

    def __init__(self) -> None:
        self.events: list[dict[str, Any]] = []

    def put(self, event: dict[str, Any]) -> None:
        """Keep one event."""
        self.events.append(event)

    def take(self) -> list[dict[str, Any]]:
        """The events kept since the last call."""
        events, self.events = self.events, []
        return events


class Sender:
    """A trial's ``report``: sends an event to the board without waiting for it (a task blocked
    in ``ray.get`` lends its CPUs to another task, which would run one trial too many)."""

    def __init__(self, board: Any) -> None:
        self.board = board
        self.sent: list[Any] = []

    def __call__(self, event: dict[str, Any]) -> None:
        """Send ``event``."""
        self.sent.append(self.board.put.remote(event))


def _trial_task(trial: Trial, cpus: float, log: Path, board: Any, *needs: Outcome) -> Outcome:
    """``worker.run_trial`` as a Ray task: its events reach the board before it ends."""
    sender = Sender(board)
    outcome = run_trial(trial, cpus, log, sender, *needs)
    ray.get(sender.sent)
    return outcome


def run(trials: list[Trial], cpus: float, gpus: float, progress: Progress) -> dict[str, Outcome]:
    """Run ``trials`` (each after its base trial when that one is among them) as Ray tasks of
    ``cpus`` and ``gpus``; their outcomes by name, each printed as it comes.

    Lines keep the order of what happened: a trial's events before its end, a trial's start
    after the end of the trial whose slot or base it took. Events taken before ``ray.wait``
    come from trials started after every end it reports; those taken after it wait for the
    next round unless their trial has ended (a trial's events reach the board before it ends).
    """
    board = Board.remote()
    task = ray.remote(_trial_task).options(num_cpus=cpus, num_gpus=gpus, max_retries=0)
    refs = {}
    for t in trials:
        needs = [refs[t.after]] if t.after in refs else []
        refs[t.name] = task.remote(t, cpus, progress.log_path(t.name), board, *needs)
    pending = {ref: name for name, ref in refs.items()}
    outcomes: dict[str, Outcome] = {}
    held: list[dict[str, Any]] = []
    while pending:
        early = held + ray.get(board.take.remote())
        ready, _ = ray.wait(list(pending), num_returns=len(pending), timeout=POLL_S)
        late = ray.get(board.take.remote())
        ended = {pending[ref] for ref in ready}
        for event in early + late:
            if event["trial"] in ended:
                progress.event(event)
        for ref in ready:
            name = pending.pop(ref)
            try:
                outcome = ray.get(ref)
            except ray.exceptions.RayError as err:  # the worker died, or its base's did
                outcome = Outcome(name, "failed", error=str(err).strip().splitlines()[0])
            progress.ended(outcome)
            outcomes[name] = outcome
        for event in early:
            if event["trial"] not in ended:
                progress.event(event)
        held = [e for e in late if e["trial"] not in ended]
    return outcomes
