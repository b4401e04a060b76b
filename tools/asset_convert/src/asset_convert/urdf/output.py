"""All-or-nothing output folders: built in a temporary sibling, renamed into place at the end."""

from __future__ import annotations

import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from asset_convert.errors import AssetConvertError


def check_destination(out_dir: Path, overwrite: bool) -> None:
    """Raise when `out_dir` exists (and `overwrite` is off) or is not a folder."""
    if out_dir.exists() and not out_dir.is_dir():
        raise AssetConvertError(f"output path {out_dir} exists and is not a folder; pick another")
    if out_dir.exists() and not overwrite:
        raise AssetConvertError(
            f"output folder {out_dir} already exists; pass --overwrite (overwrite=True) to replace"
        )


@contextmanager
def staged_folder(out_dir: Path, overwrite: bool) -> Iterator[Path]:
    """A fresh temporary folder next to `out_dir`, moved to `out_dir` only if the block succeeds."""
    check_destination(out_dir, overwrite)
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    stage = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.", suffix=".tmp", dir=out_dir.parent))
    try:
        yield stage
        if out_dir.exists():
            old = stage.with_suffix(".old")
            out_dir.rename(old)
            stage.rename(out_dir)
            shutil.rmtree(old)
        else:
            stage.rename(out_dir)
    finally:
        if stage.exists():
            shutil.rmtree(stage)
