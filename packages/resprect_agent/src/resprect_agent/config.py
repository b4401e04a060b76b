"""Typed training configs: the paper's table as defaults (docs/task.md section 8), presets.

A config is a frozen dataclass; presets, files (TOML or JSON, flat ``key = value``) and ``--set
key=value`` overrides each produce a new copy, and an unknown key fails at load time naming it.
"""

from __future__ import annotations

import dataclasses
import json
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from resprect_agent.errors import ConfigError


def _f(default: Any, help: str) -> Any:
    """A dataclass field with its one-line description (shown by ``describe``)."""
    return field(default=default, metadata={"help": help})


@dataclass(frozen=True)
class Config:
    """Every setting of a training or evaluation run."""

    learning_rate: float = _f(3e-4, "Adam learning rate of actor, critics and entropy coefficient")
    gamma: float = _f(0.99, "discount factor")
    buffer_size: int = _f(1_000_000, "replay buffer capacity in transitions")
    hidden_sizes: tuple[int, ...] = _f((2048, 2048), "hidden units per layer of actor and critics")
    batch_size: int = _f(256, "transitions per gradient step")
    target_entropy: float | None = _f(
        -15.0, "entropy target of the learned alpha; none: -dim(action)"
    )
    tau: float = _f(0.005, "polyak factor of the target critics (updated every gradient step)")
    gradient_steps: int = _f(10, "gradient steps per training iteration")
    train_freq: int = _f(10, "env steps between training iterations")
    learning_starts: int = _f(0, "env steps of uniform random actions before training starts")
    ent_coef_init: float = _f(0.01, "initial entropy coefficient alpha (learned afterwards)")
    total_timesteps: int = _f(1_000_000, "env steps of training")
    eval_every: int = _f(100_000, "env steps between deterministic evaluations")
    eval_episodes: int = _f(10, "episodes per evaluation")
    eval_only_episodes: int = _f(100, "seeded episodes reported by pretrained / demonstrations")
    eval_seed: int = _f(10_000, "seed of the first evaluation episode (episode i uses eval_seed+i)")
    train_success_window: int = _f(30, "training episodes averaged into the training success rate")
    checkpoint_every: int = _f(
        10_000,
        "env steps between checkpoints (checkpoints/last.pt), each written when the episode "
        "then running ends, so that --resume continues the run exactly",
    )
    save_buffer: bool = _f(
        True, "store the replay buffer in checkpoints (needed to resume exactly)"
    )
    log_every: int = _f(1_000, "env steps between loss / charts logs to TensorBoard")
    bf16: bool = _f(
        False,
        "matrix products in bfloat16 (float32 weights, gradients and optimiser state); "
        "faster for 2x2048 networks on CPUs with AMX, not for 2x256",
    )
    fused_adam: bool = _f(True, "use the fused Adam kernels")
    backward: str = _f(
        "manual",
        "gradients of the SAC update: manual (the hand-written backward of core.dense) or "
        "autograd (torch's, the same maths; benchmarks/sac_speed.py compares their speed)",
    )
    device: str = _f("auto", "torch device: cpu, cuda, cuda:N or auto (cuda when available)")
    torch_threads: int = _f(0, "torch intra-op threads; 0 keeps torch's default")
    gpayn_demo_transitions: int = _f(10_000, "demonstration transitions prefilled by gpayn")
    gpayn_pretrain_steps: int = _f(
        0,
        "behaviour-cloning steps of gpayn's actor on its demonstrations before the first env "
        "step (0: none, the paper)",
    )
    demo_batch_share: float = _f(
        0.0,
        "share of each minibatch drawn from gpayn's demonstrations, kept in a buffer of their "
        "own; 0: they sit in the replay buffer like any transition (the paper)",
    )
    bc_weight: float = _f(
        0.0,
        "weight of the behaviour-cloning term (the actor's deterministic action against the "
        "demonstration's) on the demonstration rows of a batch (needs demo_batch_share > 0; 0: "
        "none, the paper)",
    )
    bc_q_filter: bool = _f(
        True,
        "clone only the demonstration actions the critics value above the actor's (Nair et "
        "al. 2018's Q filter)",
    )
    hand_frame_obs: bool = _f(
        False,
        "ICubGrasp envs: add the superquadric centre in the hand frame and the hand's rotation "
        "matrix to the observation (hand_frame=True; derived from cartesian and "
        "superquadric_center, no new information); off: the authors' keys (the paper)",
    )
    ik_failure: str = _f(
        "terminate",
        "ICubGrasp envs: what a target out of the arm's reach does: terminate the episode (the "
        "paper) or hold (the target stays where it was)",
    )
    demo_close_steps: int = _f(
        500, "env steps over which the scripted demonstrations close the hand (the paper: 500)"
    )
    reptile_objects: str = _f("", "reptile meta-training objects: names, comma list or a named set")
    reptile_inner_steps: int = _f(1_000, "reptile env steps of SAC per object per meta iteration")
    reptile_meta_iterations: int = _f(100, "reptile meta iterations (objects visited round robin)")


PRESETS: dict[str, Config] = {
    "paper": Config(),
    "cpu": Config(
        hidden_sizes=(256, 256),
        buffer_size=100_000,
        total_timesteps=100_000,
        eval_every=5_000,
        eval_episodes=5,
        checkpoint_every=5_000,
        gpayn_demo_transitions=20_000,
        gpayn_pretrain_steps=30_000,
        demo_batch_share=0.5,
        bc_weight=2.5,
        bc_q_filter=False,
        demo_close_steps=40,
        hand_frame_obs=True,
        ik_failure="hold",
        reptile_inner_steps=500,
        reptile_meta_iterations=20,
    ),
    "pendulum": Config(  # SAC on Pendulum-v1 in 10k steps (the learning test, the example)
        hidden_sizes=(128, 128),
        batch_size=128,
        learning_rate=1e-3,
        buffer_size=100_000,
        train_freq=2,
        gradient_steps=1,
        learning_starts=1_000,
        ent_coef_init=1.0,
        target_entropy=None,
        total_timesteps=10_000,
        eval_every=2_000,
        eval_episodes=10,
        checkpoint_every=5_000,
    ),
}

_FIELDS = {f.name: f for f in dataclasses.fields(Config)}
_TYPES = typing.get_type_hints(Config)


def describe() -> str:
    """One line per setting: name, default of the paper preset, description."""
    return "\n".join(
        f"{n} = {getattr(Config(), n)!r}: {f.metadata['help']}" for n, f in _FIELDS.items()
    )


def _unknown(key: str, where: str) -> ConfigError:
    """The one-line error of a key that Config does not hold."""
    return ConfigError(f"unknown config key {key!r} in {where}; known keys: {', '.join(_FIELDS)}")


def _coerce(key: str, value: Any, where: str) -> Any:
    """Convert ``value`` (a string from --set or a JSON/TOML value) to the type of ``key``."""
    kind = _TYPES[key]
    try:
        if kind is bool:
            if isinstance(value, str):
                if value.lower() not in ("true", "false", "1", "0"):
                    raise ValueError(value)
                return value.lower() in ("true", "1")
            return bool(value)
        if kind == tuple[int, ...]:
            items = value.split(",") if isinstance(value, str) else value
            return tuple(int(v) for v in items)
        if kind == (float | None):
            if value is None or (isinstance(value, str) and value.lower() in ("none", "auto")):
                return None
            return float(value)
        return kind(value)
    except (TypeError, ValueError):
        raise ConfigError(
            f"config key {key!r} in {where}: cannot read {value!r} as {kind}"
        ) from None


def with_values(config: Config, values: dict[str, Any], where: str) -> Config:
    """A copy of ``config`` with ``values`` applied; unknown keys fail naming ``where``."""
    for key in values:
        if key not in _FIELDS:
            raise _unknown(key, where)
    return dataclasses.replace(config, **{k: _coerce(k, v, where) for k, v in values.items()})


def read_file(path: Path) -> dict[str, Any]:
    """The flat key/value table of a TOML or JSON config file."""
    try:
        text = Path(path).read_text()
    except OSError as err:
        raise ConfigError(f"cannot read config file {path}: {err.strerror}") from None
    try:
        if Path(path).suffix == ".toml":
            import tomllib

            data = tomllib.loads(text)
        else:
            data = json.loads(text)
    except ValueError as err:
        raise ConfigError(
            f"config file {path} is not valid {Path(path).suffix[1:]}: {err}"
        ) from None
    if not isinstance(data, dict):
        raise ConfigError(f"config file {path} must hold a table of key = value")
    return data


def parse_overrides(items: list[str]) -> dict[str, str]:
    """``["key=value", ...]`` from --set into a dict."""
    pairs = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep:
            raise ConfigError(f"--set {item!r}: expected key=value")
        pairs[key.strip()] = value.strip()
    return pairs


def load_config(
    preset: str = "paper", file: Path | None = None, overrides: list[str] | None = None
) -> Config:
    """The preset, then the file's values, then the --set overrides."""
    if preset not in PRESETS:
        raise ConfigError(f"unknown preset {preset!r}; choose one of: {', '.join(PRESETS)}")
    config = PRESETS[preset]
    if file is not None:
        config = with_values(config, read_file(file), f"config file {file}")
    return with_values(config, parse_overrides(overrides or []), "--set")


def to_dict(config: Config) -> dict[str, Any]:
    """The config as plain JSON values (tuples as lists)."""
    return {
        k: list(v) if isinstance(v, tuple) else v for k, v in dataclasses.asdict(config).items()
    }


def from_dict(values: dict[str, Any], where: str) -> Config:
    """A config rebuilt from ``to_dict`` output (e.g. a checkpoint's)."""
    return with_values(Config(), values, where)
