"""Making the env a run trains on: the registered id, the object(s), optional visual features."""

from __future__ import annotations

import contextlib
import importlib
from dataclasses import asdict, dataclass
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

    def to_dict(self) -> dict[str, Any]:
        """Plain values for a checkpoint."""
        return asdict(self)


def register_icub() -> None:
    """Register the ICubGrasp ids: importing `icub_grasp_env` does it (absent package: nothing)."""
    with contextlib.suppress(ImportError):
        importlib.import_module("icub_grasp_env")


def make_env(spec: EnvSpec, obj: str | None = None, device: str = "cpu") -> gym.Env:
    """A new env of ``spec`` (on ``obj`` instead of ``spec.obj`` when given)."""
    if spec.id.startswith("ICubGrasp"):
        register_icub()
    kwargs: dict[str, Any] = {}
    name = obj or spec.obj
    if name is not None:  # "a,b" on the command line is the env's list ["a", "b"]
        names = [n.strip() for n in name.split(",") if n.strip()]
        if not names:
            raise EnvSetupError(f"--obj {name!r} names no object; give a name or a comma list")
        kwargs["obj"] = names if "," in name else names[0]
    if spec.features != "none":
        kwargs["obs_mode"] = "pixels"
    if spec.id.startswith("ICubGrasp"):
        if spec.hand_frame:
            kwargs["hand_frame"] = True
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
        raise EnvSetupError(f"cannot make env {spec.id!r}: {err}") from None
    if spec.features != "none":
        from resprect_agent.features import FlareObservation, make_encoder

        encoder = make_encoder(spec.features, weights=spec.weights, device=device)
        env = FlareObservation(env, encoder)
    if not isinstance(env.action_space, gym.spaces.Box):
        raise EnvSetupError(f"env {spec.id!r} has action space {env.action_space}; SAC needs a Box")
    return env
