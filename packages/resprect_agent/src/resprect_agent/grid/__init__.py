"""Experiment grids on Ray: ``python -m resprect_agent.grid GRID.toml`` (see ``__main__``).

One concept per module: the grid file (``spec``), its trials and their run folders
(``trials``), one trial in a Ray worker (``worker``), Ray as the engine (``engine``, imported
only where Ray is installed), progress lines and the summary (``progress``), the wall-time
estimate (``estimate``).
"""
