"""resprect_agent: SAC, residual SAC with warm-started critics (RESPRECT), baselines."""

from resprect_agent.policy import TrainedPolicy

__all__ = ["TrainedPolicy"]
