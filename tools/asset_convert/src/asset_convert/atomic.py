"""Atomic file and folder writes: a unique temporary name in the same folder, then a rename.

The one copy of this logic for the whole repository. It lives in the converter, the lowest layer:
`icub_grasp_env` imports `asset_convert` (and `resprect_agent` imports both), while the converter
imports neither, so every package can use it without reversing the import direction.

A temporary file is `.{name}.{32 hex digits}.tmp` next to its target, created exclusively, so two
writers of the same path never share one, and a run killed while writing leaves only names that
match the glob `.{name}.*.tmp` (`resprect_agent.train` removes those of its checkpoint on start).

A temporary folder (`temp_folder`) also names its writer: `.{name}.{32 hex}.{host}-{pid}.tmp`
(`host`: 8 hex digits of this machine's hostname hash). `remove_stale_folders` deletes those of
this machine whose pid is no running process (a conversion killed with -9), by this pid rule
alone, never by age: a live writer's folder is kept however long it takes, and folders of another
machine (a library on a network share) or without a writer tag are left alone.
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import socket
import uuid
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import BinaryIO


def temp_sibling(path: Path, suffix: str = ".tmp") -> Path:
    """A fresh hidden name next to `path`: `.{name}.{random hex}{suffix}`."""
    return path.with_name(f".{path.name}.{uuid.uuid4().hex}{suffix}")


@contextmanager
def atomic_file(path: str | os.PathLike[str], *, fsync: bool = False) -> Iterator[BinaryIO]:
    """A binary file to write `path`'s new contents into; renamed onto `path` when the block ends.

    Readers see either the old or the whole new file. The temporary file is removed when the
    block raises. `fsync=True` also flushes it to disk before the rename (checkpoints).
    """
    path = Path(path)
    tmp = temp_sibling(path)
    try:
        with open(tmp, "xb") as stream:
            yield stream
            if fsync:
                stream.flush()
                os.fsync(stream.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_bytes(path: str | os.PathLike[str], data: bytes) -> None:
    """Write `data` to `path` atomically."""
    with atomic_file(path) as stream:
        stream.write(data)


def write_text(path: str | os.PathLike[str], text: str, encoding: str = "utf-8") -> None:
    """Write `text` to `path` atomically."""
    write_bytes(path, text.encode(encoding))


def _host() -> str:
    """This machine's tag in temporary folder names: 8 hex digits of its hostname's hash."""
    return hashlib.sha256(socket.gethostname().encode()).hexdigest()[:8]


TEMP_FOLDER = re.compile(r"^\..+\.[0-9a-f]{32}\.(?P<host>[0-9a-f]{8})-(?P<pid>[0-9]+)\.tmp$")


def temp_folder(parent: Path, name: str) -> Path:
    """A fresh hidden folder in `parent` to build `name` in before it is moved into place; its
    name carries this machine's tag and this process's pid (see `remove_stale_folders`)."""
    parent.mkdir(parents=True, exist_ok=True)
    path = temp_sibling(parent / name, f".{_host()}-{os.getpid()}.tmp")
    path.mkdir()
    return path


def _running(pid: int) -> bool:
    """True when a process `pid` exists on this machine (another user's included)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def remove_stale_folders(parent: Path) -> list[Path]:
    """Delete the temporary folders in `parent` left by killed writers on this machine (their
    pid is no running process) and return them; POSIX only (elsewhere nothing is removed)."""
    if os.name != "posix" or not parent.is_dir():
        return []
    stale = []
    for path in parent.iterdir():
        match = TEMP_FOLDER.match(path.name)
        ours = match is not None and path.is_dir() and match["host"] == _host()
        if ours and not _running(int(match["pid"])):
            shutil.rmtree(path, ignore_errors=True)
            stale.append(path)
    return stale


def replace_folder(built: Path, target: Path) -> None:
    """Move the finished folder `built` to `target`, replacing an older one (call under a lock)."""
    old = None
    if target.exists():
        old = temp_sibling(target, ".old")
        os.replace(target, old)
    os.replace(built, target)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)
