"""Base policies shipped with the package, loaded by name (``--base procedural``); see README.md
beside this file for how each was made and what it reaches."""

from __future__ import annotations

from pathlib import Path

FOLDER = Path(__file__).parent
SHIPPED = {"procedural": FOLDER / "procedural.pt"}
DEFAULT = "procedural"  # the base of the residual methods when --base is not given


def base_path(base: str | Path) -> Path:
    """The file of a shipped base's name; any other value is a checkpoint or run folder path."""
    if str(base) in SHIPPED and not Path(base).exists():
        return SHIPPED[str(base)]
    return Path(base)
