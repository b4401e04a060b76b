"""Making the env a run trains on: the registered id, the object(s), optional visual features.

Any registered Gymnasium env with a Box action space trains (its Dict or goal observation is
flattened by ``core.flatten``); gymnasium-robotics' ids are registered when that package is
installed (the ``robotics`` extra), and their ``info["success"]`` is read as ``is_success``.
"""

from __future__ import annotations

import contextlib
import importlib
import io
import traceback
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym

from resprect_agent.errors import EnvSetupError

FEATURES = ("none", "small", "mae")


@dataclass(frozen=True)
class EnvSpec:
    """How to make the env: id, object(s), episode cap and visual features."""

    id: str = "ICubGrasp-v0"
    obj: str | None = None
    max_episode_steps: int | None = None
    features: str = "none"
    weights: str | None = None
    hand_frame: bool = False  # ICubGrasp envs: the hand-frame observation keys (hand_frame_obs)
    ik_failure: str = "terminate"  # ICubGrasp envs: "terminate" or "hold" (Config.ik_failure)
    grasp_planner: str = "superquadrics"  # ICubGrasp envs: or "vgn" (Config.grasp_planner)
    vgn_weights: str | None = None  # ICubGrasp envs with VGN: its weights file (None: env var)
    privileged: bool = False  # ICubGrasp envs: the true object pose too (ppo's critic)
    elapsed: bool = False  # ICubGrasp envs: the steps since the reset (elapsed_obs)

    def to_dict(self) -> dict[str, Any]:
        """Plain values for a checkpoint."""
        return asdict(self)


def register_icub() -> None:
    """Register the ICubGrasp ids: importing `icub_grasp_env` does it (absent package: nothing)."""
    with contextlib.suppress(ImportError):
        importlib.import_module("icub_grasp_env")


def register_robotics() -> bool:
    """Register gymnasium-robotics' ids; False where that package is not installed. Its import
    prints a Farama notice to stderr (1.4.2: the Adroit Dense-v1 rewards changed in 1.2.1), kept
    out of the CLI's one-line errors."""
    try:
        with contextlib.redirect_stderr(io.StringIO()):
            robotics = importlib.import_module("gymnasium_robotics")
    except ImportError:
        return False
    gym.register_envs(robotics)
    return True


class IsSuccessInfo(gym.Wrapper):
    """Copies ``info["success"]`` (gymnasium-robotics' Adroit tasks) to ``info["is_success"]``."""

    def step(self, action: Any) -> tuple[Any, Any, bool, bool, dict[str, Any]]:
        """The env's step, ``is_success`` added where the env names it ``success``."""
        obs, reward, terminated, truncated, info = self.env.step(action)
        if "is_success" not in info and "success" in info:
            info = {**info, "is_success": bool(info["success"])}
        return obs, reward, terminated, truncated, info


def make_env(spec: EnvSpec, obj: str | None = None, device: str = "cpu") -> gym.Env:
    """A new env of ``spec`` (on ``obj`` instead of ``spec.obj`` when given)."""
    icub = spec.id.startswith("ICubGrasp")
    if icub:
        register_icub()
    known = icub or ":" in spec.id or spec.id in gym.registry or register_robotics()
    kwargs: dict[str, Any] = {}
    name = obj or spec.obj
    if name is not None:  # "a,b" on the command line is the env's list ["a", "b"]
        names = [n.strip() for n in name.split(",") if n.strip()]
        if not names:
            raise EnvSetupError(f"--obj {name!r} names no object; give a name or a comma list")
        kwargs["obj"] = names if "," in name else names[0]
    if spec.features != "none":
        kwargs["obs_mode"] = "pixels"
    if icub:
        if spec.privileged:
            kwargs["privileged"] = True
        if spec.hand_frame:
            kwargs["hand_frame"] = True
        if spec.elapsed:
            kwargs["elapsed"] = True
        if spec.ik_failure != "terminate":
            kwargs["ik_failure"] = spec.ik_failure
        if spec.grasp_planner != "superquadrics":
            kwargs["grasp_planner"] = spec.grasp_planner
            kwargs["vgn_weights"] = spec.vgn_weights
    if spec.max_episode_steps is not None:
        kwargs["max_episode_steps"] = spec.max_episode_steps
    try:
        env = gym.make(spec.id, **kwargs)
    except gym.error.Error as err:
        hint = "" if known else " (gymnasium-robotics ids need: pip install -e '.[robotics]')"
        raise EnvSetupError(f"cannot make env {spec.id!r}: {err}{hint}") from None
    except AssertionError as err:  # gymnasium-robotics' goal tasks on mujoco 4 (README)
        where = traceback.extract_tb(err.__traceback__)[-1]
        said = f": {err}" if str(err) else ""
        raise EnvSetupError(
            f"cannot make env {spec.id!r}: an assertion failed in {where.name} "
            f"({Path(where.filename).name}:{where.lineno}){said}"
        ) from None
    if not icub:
        env = IsSuccessInfo(env)
    if spec.features != "none":
        from resprect_agent.features import FlareObservation, make_encoder

        encoder = make_encoder(spec.features, weights=spec.weights, device=device)
        env = FlareObservation(env, encoder)
    if not isinstance(env.action_space, gym.spaces.Box):
        raise EnvSetupError(f"env {spec.id!r} has action space {env.action_space}; SAC needs a Box")
    return env
