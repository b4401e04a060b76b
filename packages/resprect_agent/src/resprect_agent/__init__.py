"""resprect_agent: SAC, residual SAC with warm-started critics (RESPRECT), baselines."""

__all__: list[str] = []
