"""Typed training configs: the paper's table as defaults (docs/task.md section 8), presets.

A config is a frozen dataclass; presets, files (TOML or JSON, flat ``key = value``) and ``--set
key=value`` overrides each produce a new copy, and an unknown key fails at load time naming it.
Each field also says which values it allows (``Allowed``, in its definition below): a value out
of range fails when it is read or the config is made, naming the key, the value and the range, so
that a run never starts (nor makes its folder) on a 0-wide layer, a NaN learning rate or 0 steps.
"""

from __future__ import annotations

import dataclasses
import json
import math
import re
import typing
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from icub_grasp_env.envs.termination import IK_FAILURE_MODES

from resprect_agent.errors import ConfigError

BACKWARDS = ("manual", "autograd")  # config.backward: who computes the update's gradients
DEVICE = re.compile(r"cpu|auto|cuda(:\d+)?")  # config.device: the device names a run accepts


@dataclass(frozen=True)
class Allowed:
    """The values a config key accepts: a test and the words that name them in errors."""

    test: Callable[[Any], bool]
    text: str


def _count(low: int) -> Allowed:
    """Integers from ``low`` up (sizes, counts, step numbers)."""
    return Allowed(lambda v: v >= low, f"an integer >= {low}")


def _real(low: float, high: float = math.inf, *, low_in: bool = False) -> Allowed:
    """Finite numbers in ``(low, high]`` (``[low, high]`` with ``low_in``; at inf: unbounded)."""
    above = (lambda v: v >= low) if low_in else (lambda v: v > low)
    bounds = f"{'[' if low_in else '('}{low:g}, {high:g}{']' if high < math.inf else ')'}"
    return Allowed(
        lambda v: math.isfinite(v) and above(v) and v <= high, f"a finite number in {bounds}"
    )


def _one_of(*choices: str) -> Allowed:
    """One of the named strings."""
    return Allowed(lambda v: v in choices, f"one of {', '.join(choices)}")


LAYERS = Allowed(lambda v: len(v) >= 1 and all(n >= 1 for n in v), "one or more widths, each >= 1")
ENTROPY = Allowed(lambda v: v is None or math.isfinite(v), "a finite number or none")
DEVICES = Allowed(lambda v: DEVICE.fullmatch(v) is not None, "cpu, cuda, cuda:N or auto")


def _f(default: Any, help: str, allowed: Allowed | None = None) -> Any:
    """A dataclass field with its one-line description (shown by ``describe``) and, for keys
    that do not take every value of their type, the values it allows."""
    return field(default=default, metadata={"help": help, "allowed": allowed})


@dataclass(frozen=True)
class Config:
    """Every setting of a training or evaluation run."""

    learning_rate: float = _f(
        3e-4, "Adam learning rate of actor, critics and entropy coefficient", _real(0, 1)
    )
    actor_learning_rate: float | None = _f(
        None,
        "Adam learning rate of the actor alone (CleanRL's policy_lr): a slower actor gives the "
        "critics time to correct what it exploits; none: learning_rate, the paper",
        Allowed(lambda v: v is None or 0 < v <= 1, "none or a number in (0, 1]"),
    )
    gamma: float = _f(0.99, "discount factor", _real(0, 1, low_in=True))
    buffer_size: int = _f(1_000_000, "replay buffer capacity in transitions", _count(1))
    hidden_sizes: tuple[int, ...] = _f(
        (2048, 2048), "hidden units per layer of actor and critics", LAYERS
    )
    batch_size: int = _f(256, "transitions per gradient step", _count(1))
    target_entropy: float | None = _f(
        -15.0,
        "entropy target of the learned alpha; none: -dim(action); residual methods: per unit of "
        "the residual's bound (the target plus dim(action) * ln(residual_scale))",
        ENTROPY,
    )
    tau: float = _f(
        0.005, "polyak factor of the target critics (updated every gradient step)", _real(0, 1)
    )
    gradient_steps: int = _f(10, "gradient steps per training iteration", _count(1))
    train_freq: int = _f(10, "env steps between training iterations", _count(1))
    learning_starts: int = _f(
        0, "env steps of uniform random actions before training starts", _count(0)
    )
    ent_coef_init: float = _f(
        0.01, "initial entropy coefficient alpha (learned afterwards)", _real(0)
    )
    total_timesteps: int = _f(1_000_000, "env steps of training", _count(1))
    eval_every: int = _f(100_000, "env steps between deterministic evaluations", _count(1))
    eval_episodes: int = _f(10, "episodes per evaluation", _count(1))
    eval_only_episodes: int = _f(
        100, "seeded episodes reported by pretrained / demonstrations", _count(1)
    )
    eval_seed: int = _f(
        10_000, "seed of the first evaluation episode (episode i uses eval_seed+i)", _count(0)
    )
    train_success_window: int = _f(
        30, "training episodes averaged into the training success rate", _count(1)
    )
    checkpoint_every: int = _f(
        10_000,
        "env steps between checkpoints (checkpoints/last.pt, the one before kept as "
        "checkpoints/previous.pt), each written when the episode then running ends, so that "
        "--resume continues the run exactly",
        _count(1),
    )
    save_buffer: bool = _f(
        True, "store the replay buffer in checkpoints (needed to resume exactly)"
    )
    log_every: int = _f(1_000, "env steps between loss / charts logs to TensorBoard", _count(1))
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
        _one_of(*BACKWARDS),
    )
    n_step: int = _f(
        1,
        "critics' TD targets over n-step returns: up to n rewards of the episode, discounted, "
        "then the bootstrap (uncorrected, as Rainbow and D4PG): the lift's reward reaches the "
        "approach n times sooner; 1: the paper",
        _count(1),
    )
    critic_layer_norm: bool = _f(
        False,
        "LayerNorm before each hidden ReLU of the critics (Ball et al. 2023): Q-values of "
        "actions the data lacks stay bounded instead of running away; the update then uses "
        "autograd (the hand-written backward has no LayerNorm); false: the paper",
    )
    td_target_max: float | str | None = _f(
        None,
        "upper bound of the critics' TD targets: the largest return the task can give, so that "
        "Q cannot run away above what any episode earns; task: the env's own bound, its "
        "max_return (ICubGrasp: 150, docs/task.md section 5; unbounded where an env has none); "
        "none: unbounded, the paper",
        Allowed(
            lambda v: v is None or v == "task" or (isinstance(v, float) and math.isfinite(v)),
            "a finite number, task or none",
        ),
    )
    device: str = _f(
        "auto", "torch device: cpu, cuda, cuda:N or auto (cuda when available)", DEVICES
    )
    torch_threads: int = _f(
        0, "torch intra-op threads; 0: the rule of core.sac.resolve_threads", _count(0)
    )
    gpayn_demo_transitions: int = _f(
        10_000, "demonstration transitions prefilled by gpayn", _count(1)
    )
    gpayn_pretrain_steps: int = _f(
        0,
        "behaviour-cloning steps of gpayn's actor on its demonstrations before the first env "
        "step (0: none, the paper)",
        _count(0),
    )
    demo_batch_share: float = _f(
        0.0,
        "share of each minibatch drawn from gpayn's demonstrations, kept in a buffer of their "
        "own; 0: they sit in the replay buffer like any transition (the paper)",
        Allowed(lambda v: 0 <= v < 1, "a number in [0, 1)"),
    )
    bc_weight: float = _f(
        0.0,
        "weight of the behaviour-cloning term (the actor's deterministic action against the "
        "demonstration's) on the demonstration rows of a batch (needs demo_batch_share > 0; 0: "
        "none, the paper)",
        _real(0, low_in=True),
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
    elapsed_obs: bool = _f(
        False,
        "ICubGrasp envs: add the env steps since the reset (elapsed=True, in hundreds), the "
        "clock a cloned schedule needs; off: the authors' keys (the paper)",
    )
    object_pose_obs: bool = _f(
        False,
        "ICubGrasp envs: add the object's true pose (object_pose: position and wxyz quaternion) "
        "to the observation, a stand-in for the object the paper's visual features see when a "
        "run has none; off: the authors' state keys (the paper observes features too)",
    )
    ik_failure: str = _f(
        "terminate",
        "ICubGrasp envs: what a target out of the arm's reach does: terminate the episode (the "
        "paper) or hold (the target stays where it was)",
        _one_of(*IK_FAILURE_MODES),
    )
    grasp_planner: str = _f(
        "superquadrics",
        "ICubGrasp envs: the grasp planner of each episode start, superquadrics or vgn (VGN's "
        "network; needs vgn_weights or $ICUB_GRASP_VGN_WEIGHTS)",
        _one_of("superquadrics", "vgn"),
    )
    vgn_weights: str = _f(
        "",
        "ICubGrasp envs with grasp_planner=vgn: path of VGN's vgn_conv.pth (ethz-asl/vgn, BSD "
        "3-Clause); empty: $ICUB_GRASP_VGN_WEIGHTS",
    )
    demo_close_steps: int = _f(
        500,
        "env steps over which the scripted demonstrations close the hand (the paper: 500)",
        _count(1),
    )
    critic_burn_in: int = _f(
        0,
        "methods from a base (finetune, residual, resprect): env steps at the start of a fresh "
        "run in which only the critics train (the actor and alpha stay as they are; Silver et "
        "al. 2018's burn-in for residual policies); 0: none, the paper",
        _count(0),
    )
    residual_init_std: float = _f(
        0.0,
        "residual methods: > 0 starts the residual actor at mean 0 with this std (before the "
        "tanh) for every state, so the first actions are the base's plus that noise (Silver et "
        "al. 2018 start residuals at zero); 0: random, the paper",
        Allowed(lambda v: v == 0 or 0.01 <= v <= 1, "0 or a number in [0.01, 1]"),
    )
    residual_scale: float = _f(
        1.0,
        "residual methods: the residual's bound as a fraction of each action entry's half range, "
        "so the total action stays that near the base's (the perturbation bound of BCQ, Fujimoto "
        "et al. 2019); 1: the full range, the paper",
        _real(0, 1),
    )
    residual_penalty: float = _f(
        0.0,
        "residual methods: weight of mean|Q| * mean((mu / bound)^2) in the actor loss, mu the "
        "residual actor's deterministic action and bound its half range (residual_scale of the "
        "action's), held near the base where the critics give no reason to leave it (TD3+BC's "
        "scale, with the base as the data); 0: none, the paper",
        _real(0, low_in=True),
    )
    demo_noise: float = _f(
        0.0,
        "std of Gaussian noise added to gpayn's demonstration actions (DART, Laskey et al. "
        "2017): the demonstrator corrects it, so the clone learns to recover from states off "
        "the scripted path; 0: none, the paper",
        _real(0, 1, low_in=True),
    )
    reptile_objects: str = _f("", "reptile meta-training objects: names, comma list or a named set")
    reptile_inner_steps: int = _f(
        1_000, "reptile env steps of SAC per object per meta iteration", _count(1)
    )
    reptile_meta_iterations: int = _f(
        100, "reptile meta iterations (objects visited round robin)", _count(1)
    )
    # ppo: rsl_rl's PPO (methods/ppo.py); its networks take hidden_sizes and gamma from above,
    # the defaults are rsl_rl's own (its PPO class and Isaac Lab's runner settings)
    ppo_num_envs: int = _f(64, "ppo: parallel envs of the vector env", _count(1))
    ppo_vectorization: str = _f(
        "async",
        "ppo: async (one env per process) or sync (all envs in the training process)",
        _one_of("async", "sync"),
    )
    ppo_steps_per_env: int = _f(24, "ppo: env steps per env in each rollout", _count(1))
    ppo_epochs: int = _f(5, "ppo: passes over each rollout", _count(1))
    ppo_mini_batches: int = _f(4, "ppo: minibatches per pass", _count(1))
    ppo_learning_rate: float = _f(
        1e-3, "ppo: initial Adam learning rate (then adapted to ppo_desired_kl)", _real(0, 1)
    )
    ppo_desired_kl: float = _f(
        0.01, "ppo: the KL divergence per update that the learning rate is adapted to", _real(0)
    )
    ppo_clip: float = _f(0.2, "ppo: clip range of the probability ratio and value", _real(0, 1))
    ppo_lam: float = _f(0.95, "ppo: GAE lambda", _real(0, 1, low_in=True))
    ppo_entropy_coef: float = _f(0.01, "ppo: weight of the entropy bonus", _real(0, low_in=True))
    ppo_value_loss_coef: float = _f(1.0, "ppo: weight of the value loss", _real(0))
    ppo_max_grad_norm: float = _f(1.0, "ppo: gradient norm clip", _real(0))
    ppo_init_std: float = _f(1.0, "ppo: initial std of the Gaussian policy", _real(0))
    ppo_obs_normalization: bool = _f(
        True, "ppo: normalise observations by running mean and std (rsl_rl's normaliser)"
    )
    ppo_privileged_critic: bool = _f(
        False,
        "ppo on ICubGrasp envs: the critic also sees the true object pose (an asymmetric "
        "actor-critic); the actor never does",
    )

    def __post_init__(self) -> None:
        """Every value within its key's allowed range, whoever made the config."""
        for key in _FIELDS:
            _check(key, getattr(self, key), "Config")


_FIELDS = {f.name: f for f in dataclasses.fields(Config)}
_TYPES = typing.get_type_hints(Config)


def _check(key: str, value: Any, where: str) -> None:
    """The one-line error of a value outside what ``key`` allows (named by ``where``)."""
    allowed = _FIELDS[key].metadata["allowed"]
    if allowed is not None and not allowed.test(value):
        raise ConfigError(
            f"config key {key!r} in {where}: {value!r} is not allowed; use {allowed.text}"
        )


PRESETS: dict[str, Config] = {
    "paper": Config(),
    "cpu": Config(
        hidden_sizes=(256, 256),
        buffer_size=100_000,
        total_timesteps=100_000,
        eval_every=5_000,
        eval_episodes=10,  # best.pt is chosen on them: 5 moved it by chance
        checkpoint_every=5_000,
        gpayn_demo_transitions=20_000,
        gpayn_pretrain_steps=30_000,
        demo_batch_share=0.5,
        bc_weight=2.5,
        bc_q_filter=False,
        demo_close_steps=40,
        demo_noise=0.3,
        residual_init_std=0.1,  # the residual methods start at the base, exploring around it
        critic_burn_in=5_000,  # from a base, the critics first learn the new object alone
        residual_scale=0.1,  # and the residual stays within 0.1 of each action's half range
        td_target_max="task",  # Q bounded by the task's largest return
        hand_frame_obs=True,
        ik_failure="hold",
        reptile_inner_steps=500,
        reptile_meta_iterations=20,
        ppo_num_envs=8,
        ppo_steps_per_env=64,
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


def describe() -> str:
    """One line per setting: name, default of the paper preset, description, allowed values."""
    return "\n".join(
        f"{n} = {getattr(Config(), n)!r}: {f.metadata['help']}"
        + (f"; allowed: {f.metadata['allowed'].text}" if f.metadata["allowed"] else "")
        for n, f in _FIELDS.items()
    )


def _unknown(key: str, where: str) -> ConfigError:
    """The one-line error of a key that Config does not hold."""
    return ConfigError(f"unknown config key {key!r} in {where}; known keys: {', '.join(_FIELDS)}")


def _coerce(key: str, value: Any, where: str) -> Any:
    """Convert ``value`` (a string from --set or a JSON/TOML value) to the type of ``key``,
    checked against the values the key allows."""
    kind = _TYPES[key]
    try:
        typed = _convert(kind, value)
    except (TypeError, ValueError):
        allowed = _FIELDS[key].metadata["allowed"]
        fix = f"; use {allowed.text}" if allowed is not None else ""
        fix = "; use true or false" if kind is bool else fix
        raise ConfigError(
            f"config key {key!r} in {where}: cannot read {value!r} as "
            f"{getattr(kind, '__name__', kind)}{fix}"
        ) from None
    _check(key, typed, where)
    return typed


def _convert(kind: Any, value: Any) -> Any:
    """``value`` as ``kind`` (bool, a tuple of ints, a float or None, or what ``kind()`` makes);
    TypeError or ValueError where it cannot be read so."""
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
    if kind == (float | str | None):  # a number, none, or a word the key names
        if value is None or (isinstance(value, str) and value.lower() == "none"):
            return None
        return value.lower() if isinstance(value, str) and value.isalpha() else float(value)
    return kind(value)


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
