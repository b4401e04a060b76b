"""The grid's wall time, estimated before it starts from the training CLI's measured rates."""

from __future__ import annotations

import heapq
import os

import torch

from resprect_agent.config import PRESETS, with_values
from resprect_agent.grid.trials import Trial
from resprect_agent.methods import get_method
from resprect_agent.train import GPAYN_SETUP_S, duration_text, estimated_seconds


def trial_seconds(trial: Trial) -> float | None:
    """A trial's wall time at one CPU from ``train.estimated_seconds`` (G-PAYN's set-up and
    Reptile's meta-training steps added); 0 for evaluation-only methods, None where nothing
    was measured (visual features, other network widths)."""
    method = get_method(trial.method)
    if not method.trains:
        return 0.0
    config = with_values(PRESETS[trial.preset], trial.values, "the grid")
    if method.name == "reptile":
        meta = config.reptile_meta_iterations * config.reptile_inner_steps
        config = with_values(config, {"total_timesteps": config.total_timesteps + meta}, "reptile")
    seconds = estimated_seconds(config, torch.device("cpu"), "none")
    if seconds is not None and method.name == "gpayn" and config.gpayn_pretrain_steps:
        seconds += GPAYN_SETUP_S
    return seconds


def wall_seconds(trials: list[Trial], slots: int) -> float | None:
    """The grid's wall time on ``slots`` trials at once: base trials first, each other trial
    on the first free slot after its base; None where a trial has no estimate."""
    durations = {t.name: trial_seconds(t) for t in trials}
    if any(d is None for d in durations.values()):
        return None
    ends: dict[str, float] = {}
    free = [0.0] * slots
    for t in sorted(trials, key=lambda t: (t.in_report, -durations[t.name])):
        start = max(heapq.heappop(free), ends.get(t.after, 0.0))
        ends[t.name] = start + durations[t.name]
        heapq.heappush(free, ends[t.name])
    return max(ends.values(), default=0.0)


def local_cores() -> int:
    """The cores this process may use (its CPU affinity where the OS has one)."""
    usable = getattr(os, "sched_getaffinity", None)
    return len(usable(0)) if usable else os.cpu_count() or 1


def estimate_line(trials: list[Trial], slots: int, gpus: float) -> str:
    """The line printed before a grid starts: its trials and their estimated wall time with
    ``slots`` trials running at once."""
    slots = max(1, slots)
    seconds = None if gpus > 0 else wall_seconds(trials, slots)
    head = f"{len(trials)} trials to run, {slots} at a time"
    if seconds is None:
        return (
            f"{head}; no wall-time estimate (no rate measured for GPUs, these networks, features)"
        )
    return (
        f"{head}: about {duration_text(seconds)}, estimated from the training CLI's rates measured "
        "on a 2-core CPU (evaluation-only trials not counted; the machine's load moves it 2x)"
    )
