"""Atomic file and folder writes: write under a temporary name in the same folder, then rename."""

from __future__ import annotations

import os
import shutil
import uuid
from pathlib import Path


def write_text(path: Path, text: str) -> None:
    """Write `text` to `path` so that readers see either the old or the whole new file."""
    tmp = path.with_name(f".{path.name}.{uuid.uuid4().hex}.tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


def temp_folder(parent: Path, name: str) -> Path:
    """A fresh hidden folder in `parent` to build `name` in before it is moved into place."""
    parent.mkdir(parents=True, exist_ok=True)
    path = parent / f".{name}.{uuid.uuid4().hex}.tmp"
    path.mkdir()
    return path


def replace_folder(built: Path, target: Path) -> None:
    """Move the finished folder `built` to `target`, replacing an older one (call under a lock)."""
    old = None
    if target.exists():
        old = target.with_name(f".{target.name}.{uuid.uuid4().hex}.old")
        os.replace(target, old)
    os.replace(built, target)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)
