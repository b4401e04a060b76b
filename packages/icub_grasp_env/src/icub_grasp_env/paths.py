"""Where the env's generated models live on disk (the object library's folder is the converter's:
`icub_grasp_env.converter.default_library`)."""

from __future__ import annotations

import os
from pathlib import Path

import platformdirs

APP_NAME = "icub_grasp"


def cache_dir() -> Path:
    """Folder for generated robot models and built-in objects: `$ICUB_GRASP_CACHE` or user cache."""
    root = os.environ.get("ICUB_GRASP_CACHE")
    path = Path(root).expanduser() if root else Path(platformdirs.user_cache_dir(APP_NAME))
    path.mkdir(parents=True, exist_ok=True)
    return path
