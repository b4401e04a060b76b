"""resprect_agent: SAC, residual SAC with warm-started critics (RESPRECT), baselines."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from resprect_agent.policy import TrainedPolicy

__all__ = ["TrainedPolicy"]


def __getattr__(name: str):
    """``TrainedPolicy`` imported on first use, so the CLIs that need no torch start fast."""
    if name == "TrainedPolicy":
        from resprect_agent.policy import TrainedPolicy

        return TrainedPolicy
    raise AttributeError(f"module 'resprect_agent' has no attribute {name!r}")
