"""The grid file (TOML): what it may hold, read and checked before any trial starts.

Every mistake is one ``GridError`` line naming the file and the key.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from resprect_agent.bases import SHIPPED, base_path
from resprect_agent.config import PRESETS, with_values
from resprect_agent.errors import ConfigError, GridError, UnknownMethodError
from resprect_agent.methods import get_method

KEYS = {
    "methods": "method names, one line of the figure each",
    "objects": "objects (names, comma lists or named sets), one column of panels each",
    "seeds": "seeds of every (method, object, planner, preset)",
    "planners": "grasp_planner values, one row of panels each (default: superquadrics)",
    "presets": "config presets (default: cpu)",
    "set": "config values of every trial, a table of key = value",
    "method_set": "config values of one method's trials over [set]: [method_set.NAME] tables "
    "of key = value (e.g. the from-scratch methods' longer budget)",
    "resources": "what one trial takes: cpus (default 1), gpus (default 0)",
    "base": "base of the methods that need one: a [bases] table's name, a shipped base or a "
    "checkpoint / run folder (default: the shipped procedural)",
    "bases": "base trials, [bases.NAME] with method, obj, seed, preset, planner, set",
    "env": "registered env id (default ICubGrasp-v0)",
    "max_episode_steps": "episode cap of every trial (default: the env's)",
    "out": "folder of the grid's runs, log and report (default runs/grid-<file name>)",
    "reference": "method the report's speed-up is measured against (default: gpayn if listed, "
    "else the first method)",
    "reach": "success level of the report's steps-to-level table (default 0.5)",
}
BASE_KEYS = ("method", "obj", "seed", "preset", "planner", "set")
RESOURCE_KEYS = ("cpus", "gpus")


@dataclass(frozen=True)
class BaseTrial:
    """A ``[bases.NAME]`` table: the trial that trains a base policy for others."""

    name: str
    method: str
    obj: str | None
    seed: int
    preset: str
    planner: str
    values: dict[str, Any]


@dataclass(frozen=True)
class GridSpec:
    """A checked grid file."""

    path: Path
    methods: list[str]
    objects: list[str | None]  # [None]: the env's own object (envs other than ICubGrasp)
    seeds: list[int]
    planners: list[str]
    presets: list[str]
    values: dict[str, Any]
    method_values: dict[str, dict[str, Any]]  # [method_set.NAME]: over values, for NAME's trials
    cpus: float
    gpus: float
    base: str | None
    bases: dict[str, BaseTrial]
    env: str
    max_episode_steps: int | None
    out: Path
    reference: str
    reach: float


def load_grid(path: Path) -> GridSpec:
    """Read and check a grid file; the first problem raises a one-line ``GridError``."""
    import tomllib  # Python 3.11+, as the training CLI's TOML config files

    try:
        data = tomllib.loads(Path(path).read_text())
    except OSError as err:
        raise GridError(f"cannot read grid file {path}: {err.strerror}") from None
    except tomllib.TOMLDecodeError as err:
        raise GridError(f"grid file {path} is not valid TOML: {err}") from None
    where = f"grid file {path}"
    _known(data, KEYS, where)
    methods = _names(data, "methods", where, required=True)
    for name in methods:
        _method(name, f"{where}: methods")
    env = _typed(data, "env", str, "ICubGrasp-v0", where)
    icub = env.startswith("ICubGrasp")
    objects = _names(data, "objects", where, required=icub)
    if icub:
        for obj in objects:
            _check_object(obj, f"{where}: objects")
    seeds = data.get("seeds", [0])
    if not (isinstance(seeds, list) and seeds) or not all(
        isinstance(s, int) and not isinstance(s, bool) and s >= 0 for s in seeds
    ):
        raise GridError(f"{where}: seeds must be a non-empty list of integers >= 0, got {seeds!r}")
    planners = _names(data, "planners", where, default=["superquadrics"])
    presets = _names(data, "presets", where, default=["cpu"])
    for preset in presets:
        _preset(preset, f"{where}: presets")
    values = _table(data, "set", where)
    cpus, gpus = _resources(data.get("resources", {}), where)
    for preset in presets:
        for planner in planners:
            _config(preset, {**values, "grasp_planner": planner}, cpus, f"{where} [set]")
    method_values = _method_values(data, methods, values, presets, planners, cpus, where)
    defaults = BaseTrial("", "", None, 0, presets[0], planners[0], values)
    bases = {
        name: _base_trial(name, table, defaults, cpus, icub, f"{where} [bases.{name}]")
        for name, table in _table(data, "bases", where).items()
    }
    base = data.get("base")
    if base is not None and not isinstance(base, str):
        raise GridError(f"{where}: base must be a string, got {base!r}")
    if base is not None and base not in bases and not base_path(base).exists():
        raise GridError(
            f"{where}: base {base!r} is neither a [bases] table ({', '.join(bases) or 'none'}), a "
            f"shipped base ({', '.join(SHIPPED)}) nor an existing checkpoint or run folder"
        )
    reference = data.get("reference", "gpayn" if "gpayn" in methods else methods[0])
    if reference not in methods:
        raise GridError(f"{where}: reference {reference!r} is not one of the methods {methods}")
    reach = data.get("reach", 0.5)
    if not isinstance(reach, (int, float)) or not (0 < reach <= 1):
        raise GridError(f"{where}: reach must be a number in (0, 1], got {reach!r}")
    steps = data.get("max_episode_steps")
    if steps is not None and not (isinstance(steps, int) and steps >= 1):
        raise GridError(f"{where}: max_episode_steps must be an integer >= 1, got {steps!r}")
    out = Path(_typed(data, "out", str, f"runs/grid-{Path(path).stem}", where))
    return GridSpec(
        Path(path), methods, objects, seeds, planners, presets, values, method_values, cpus,
        gpus, base, bases, env, steps, out, reference, float(reach),
    )  # fmt: skip


def _known(table: dict[str, Any], keys: Any, where: str) -> None:
    """Refuse a key that ``keys`` does not hold."""
    for key in table:
        if key not in keys:
            raise GridError(f"{where}: unknown key {key!r}; known keys: {', '.join(keys)}")


def _typed(data: dict[str, Any], key: str, kind: type, default: Any, where: str) -> Any:
    """``data[key]`` when it is a ``kind``, ``default`` when absent."""
    value = data.get(key, default)
    if not isinstance(value, kind):
        raise GridError(f"{where}: {key} must be a {kind.__name__}, got {value!r}")
    return value


def _names(
    data: dict[str, Any],
    key: str,
    where: str,
    default: list[str] | None = None,
    required: bool = False,
) -> list[Any]:
    """A non-empty list of strings (``[None]``: absent and not required, without a default)."""
    if key not in data:
        if required:
            raise GridError(f"{where}: {key} is missing; give a list such as {key} = [...]")
        return default or [None]
    value = data[key]
    if not (isinstance(value, list) and value and all(isinstance(v, str) for v in value)):
        raise GridError(f"{where}: {key} must be a non-empty list of strings, got {value!r}")
    return value


def _table(data: dict[str, Any], key: str, where: str) -> dict[str, Any]:
    """A sub-table (empty when absent)."""
    value = data.get(key, {})
    if not isinstance(value, dict):
        raise GridError(f"{where}: {key} must be a table ([{key}]), got {value!r}")
    return value


def _method(name: str, where: str) -> Any:
    """The method called ``name``."""
    try:
        return get_method(name)
    except UnknownMethodError as err:
        raise GridError(f"{where}: {err}") from None


def _preset(name: str, where: str) -> str:
    """``name`` when it is a preset of the training CLI."""
    if name not in PRESETS:
        raise GridError(f"{where}: unknown preset {name!r}; choose from {', '.join(PRESETS)}")
    return name


def _check_object(obj: str, where: str) -> None:
    """An ICubGrasp object: a named set, or names the object library resolves."""
    from icub_grasp_env.errors import IcubGraspError
    from icub_grasp_env.objects import object_sets, resolve

    if obj in object_sets():
        return
    for name in (n.strip() for n in obj.split(",")):
        try:
            resolve(name)
        except IcubGraspError as err:
            raise GridError(f"{where}: {err}") from None


def _method_values(
    data: dict[str, Any],
    methods: list[str],
    values: dict[str, Any],
    presets: list[str],
    planners: list[str],
    cpus: float,
    where: str,
) -> dict[str, dict[str, Any]]:
    """The ``[method_set.NAME]`` tables, each NAME one of the grid's methods and each table a
    config that builds over ``values``."""
    tables = _table(data, "method_set", where)
    for name, table in tables.items():
        at = f"{where} [method_set.{name}]"
        if name not in methods:
            raise GridError(f"{at}: {name!r} is not one of the methods {methods}")
        if not isinstance(table, dict):
            raise GridError(f"{at}: must be a table of key = value, got {table!r}")
        for preset in presets:
            for planner in planners:
                _config(preset, {**values, **table, "grasp_planner": planner}, cpus, at)
    return tables


def _resources(table: Any, where: str) -> tuple[float, float]:
    """(cpus, gpus) of one trial."""
    if not isinstance(table, dict):
        raise GridError(f"{where}: resources must be a table ([resources]), got {table!r}")
    _known(table, RESOURCE_KEYS, f"{where} [resources]")
    cpus, gpus = table.get("cpus", 1), table.get("gpus", 0)
    for key, value, positive in (("cpus", cpus, True), ("gpus", gpus, False)):
        number = isinstance(value, (int, float)) and not isinstance(value, bool)
        if not (number and math.isfinite(value) and (value > 0 if positive else value >= 0)):
            bound = "> 0" if positive else ">= 0"
            raise GridError(f"{where}: resources.{key} = {value!r}; give a number {bound}")
    return float(cpus), float(gpus)


def _config(preset: str, values: dict[str, Any], cpus: float, where: str) -> None:
    """The trial's config builds, and its torch threads fit its CPU share."""
    try:
        config = with_values(PRESETS[preset], values, where)
    except ConfigError as err:
        raise GridError(str(err)) from None
    if config.grasp_planner == "vgn":
        from icub_grasp_env.envs.vgn_planner import WEIGHTS_ENV

        weights = config.vgn_weights or os.environ.get(WEIGHTS_ENV, "")
        if not Path(weights).is_file():
            raise GridError(
                f"{where}: planner vgn needs VGN's weights file (vgn_conv.pth): set vgn_weights "
                f"= PATH or ${WEIGHTS_ENV} ("
                + (f"{weights} is not a file)" if weights else "neither is set)")
            )
    if config.torch_threads > max(1, math.floor(cpus)):
        raise GridError(
            f"{where}: torch_threads = {config.torch_threads} is more than the {cpus:g} cpus of "
            "resources.cpus; a trial's threads must fit its CPU share (0: the share's rule)"
        )


def _base_trial(
    name: str, table: Any, defaults: BaseTrial, cpus: float, icub: bool, where: str
) -> BaseTrial:
    """A checked ``[bases.NAME]`` table: its own values over ``defaults`` (the grid's first
    preset and planner, its set); ``icub``: its object is checked in the object library."""
    if not isinstance(table, dict):
        raise GridError(f"{where}: must be a table of {', '.join(BASE_KEYS)}")
    _known(table, BASE_KEYS, where)
    if "method" not in table:
        raise GridError(f"{where}: method is missing")
    method = _method(table["method"], f"{where}: method")
    if method.needs_base or not method.trains:
        raise GridError(
            f"{where}: method {method.name} cannot train a base; use one that trains from scratch"
        )
    seed = table.get("seed", 0)
    if isinstance(seed, bool) or not (isinstance(seed, int) and seed >= 0):
        raise GridError(f"{where}: seed must be an integer >= 0, got {seed!r}")
    preset = _preset(_typed(table, "preset", str, defaults.preset, where), f"{where}: preset")
    planner = _typed(table, "planner", str, defaults.planner, where)
    own = {**defaults.values, **_table(table, "set", where)}
    _config(preset, {**own, "grasp_planner": planner}, cpus, f"{where} set")
    obj = table.get("obj")
    if obj is not None and icub:
        _check_object(_typed(table, "obj", str, None, where), f"{where}: obj")
    return BaseTrial(name, method.name, obj, seed, preset, planner, own)
