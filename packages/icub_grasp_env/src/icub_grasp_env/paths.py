"""Where generated models and the user's object library live on disk."""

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


def assets_dir() -> Path:
    """The user's object library: `$ICUB_GRASP_ASSETS` or `<user data dir>/objects`."""
    root = os.environ.get("ICUB_GRASP_ASSETS")
    if root:
        return Path(root).expanduser()
    return Path(platformdirs.user_data_dir(APP_NAME)) / "objects"
