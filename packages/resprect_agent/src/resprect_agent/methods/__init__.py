"""The methods of docs/task.md section 7 by name: how each differs from plain SAC."""

from __future__ import annotations

from resprect_agent.errors import UnknownMethodError
from resprect_agent.methods.base import Context, Method
from resprect_agent.methods.demonstrations import DemonstrationsMethod
from resprect_agent.methods.finetune import FinetuneMethod
from resprect_agent.methods.gpayn import GPAYNMethod
from resprect_agent.methods.ppo import PPOMethod
from resprect_agent.methods.pretrained import PretrainedMethod
from resprect_agent.methods.reptile import ReptileMethod
from resprect_agent.methods.residual import ResidualMethod
from resprect_agent.methods.resprect import ResprectMethod
from resprect_agent.methods.sac import SACMethod

METHODS: dict[str, type[Method]] = {
    m.name: m
    for m in (
        SACMethod,
        GPAYNMethod,
        ResidualMethod,
        ResprectMethod,
        FinetuneMethod,
        ReptileMethod,
        PPOMethod,
        PretrainedMethod,
        DemonstrationsMethod,
    )
}


def get_method(name: str) -> Method:
    """A new instance of the method called ``name``; an unknown name lists the known ones."""
    if name not in METHODS:
        raise UnknownMethodError(f"unknown method {name!r}; choose one of: {', '.join(METHODS)}")
    return METHODS[name]()


__all__ = ["METHODS", "Context", "Method", "get_method"]
