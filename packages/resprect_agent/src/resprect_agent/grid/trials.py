"""The trials of a grid: each one call of the training CLI's ``train``, its run folder, its base.

A trial's arguments are those of ``python -m resprect_agent.train``; its folder under
``OUT/runs/`` tells whether it starts fresh, resumes from its last checkpoint (the CLI's exact
``--resume``) or starts again (a folder without a usable checkpoint: ``--overwrite``).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from resprect_agent.core.checkpoint import LAST, PREVIOUS
from resprect_agent.grid.spec import GridSpec
from resprect_agent.methods import get_method


@dataclass(frozen=True)
class Trial:
    """One training run of the grid."""

    name: str
    method: str
    obj: str | None
    planner: str
    preset: str
    seed: int
    values: dict[str, Any]  # config values given to --set
    out: Path
    env: str
    max_episode_steps: int | None
    base: str | None = None  # --base: a checkpoint, run folder or shipped base's name
    after: str | None = None  # the trial whose run is this trial's base
    in_report: bool = True  # base trials train on other objects: not in the figure

    def argv(self) -> list[str]:
        """The training CLI's arguments of this trial, resuming or replacing what its folder
        holds."""
        args = ["--method", self.method, "--env", self.env, "--preset", self.preset]
        args += ["--seed", str(self.seed), "--out", str(self.out), "--no-progress"]
        if self.obj is not None:
            args += ["--obj", self.obj]
        if self.max_episode_steps is not None:
            args += ["--max-episode-steps", str(self.max_episode_steps)]
        if self.base is not None:
            args += ["--base", self.base]
        for key, value in {**self.values, "grasp_planner": self.planner}.items():
            args += ["--set", f"{key}={_text(value)}"]
        return args + {"fresh": [], "resume": ["--resume"], "redo": ["--overwrite"]}[self.state()]

    def state(self) -> str:
        """``fresh`` (no run in its folder), ``resume`` (a checkpoint to continue from) or
        ``redo`` (a run without one: killed before its first checkpoint, or evaluation-only)."""
        if not (self.out / "config.json").is_file():
            return "fresh"
        trains = get_method(self.method).trains
        saved = (self.out / LAST).is_file() or (self.out / PREVIOUS).is_file()
        return "resume" if trains and saved else "redo"


def _text(value: Any) -> str:
    """A TOML value as the training CLI's --set reads it."""
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, list):
        return ",".join(str(v) for v in value)
    return "none" if value is None else str(value)


def expand(spec: GridSpec) -> list[Trial]:
    """The base trials, then every (seed, method, object, planner, preset) of the grid, in that
    order (the order they start in): every method's trials of one seed before the next seed's,
    so that a grid stopped early still compares every method. An evaluation-only method runs on
    the first seed alone: its seeded episodes do not depend on the training seed."""
    runs = spec.out.resolve() / "runs"
    common = {"env": spec.env, "max_episode_steps": spec.max_episode_steps}
    trials = [
        Trial(b.name, b.method, b.obj, b.planner, b.preset, b.seed, b.values, runs / b.name,
              **common, in_report=False)
        for b in spec.bases.values()
    ]  # fmt: skip
    axes = (spec.seeds, spec.methods, spec.objects, spec.planners, spec.presets)
    for seed, method, obj, planner, preset in itertools.product(*axes):
        if seed != spec.seeds[0] and not get_method(method).trains:
            continue
        needs = get_method(method).needs_base
        after = spec.base if needs and spec.base in spec.bases else None
        base = str(runs / after) if after else (spec.base if needs else None)
        label = (obj or spec.env).replace(",", "+")
        name = f"{method}-{label}-{planner}-{preset}-{seed}"
        values = {**spec.values, **spec.method_values.get(method, {})}
        trials.append(
            Trial(name, method, obj, planner, preset, seed, values, runs / name, **common,
                  base=base, after=after)
        )  # fmt: skip
    return trials
