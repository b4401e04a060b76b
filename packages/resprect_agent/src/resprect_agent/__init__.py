"""resprect_agent: SAC, residual SAC with warm-started critics (RESPRECT) and the paper's baselines."""

__all__: list[str] = []
