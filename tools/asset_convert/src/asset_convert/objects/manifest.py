"""The library's `manifest.json`: read it, and commit an object folder + entry under a file lock."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from filelock import FileLock

from asset_convert.atomic import replace_folder, write_text
from asset_convert.errors import AssetConvertError

MANIFEST_NAME = "manifest.json"
LOCK_NAME = ".manifest.lock"
FORMAT_VERSION = 1


def read_manifest(library: Path) -> dict[str, dict]:
    """The entries of `library` by object name; empty when the library does not exist yet."""
    path = Path(library) / MANIFEST_NAME
    if not path.is_file():
        return {}
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        return dict(data["objects"])
    except (ValueError, KeyError, TypeError) as exc:
        raise AssetConvertError(
            f"{path}: not a valid object manifest ({exc}); delete it and convert the objects again"
        ) from exc


def is_current(library: Path, name: str, source_hash: str, options_hash: str) -> bool:
    """True when `name` was converted from this very source with these options and is on disk."""
    entry = read_manifest(library).get(name)
    return (
        entry is not None
        and entry.get("source_hash") == source_hash
        and entry.get("options_hash") == options_hash
        and (Path(library) / entry["mjcf"]).is_file()
    )


def commit(library: Path, name: str, built: Path, entry: dict) -> None:
    """Move the built folder to `library/name` and record `entry`, both under the lock."""
    library = Path(library)
    with FileLock(str(library / LOCK_NAME)):
        replace_folder(built, library / name)
        objects = read_manifest(library)
        objects[name] = entry
        text = json.dumps({"format": FORMAT_VERSION, "objects": objects}, indent=1, sort_keys=True)
        write_text(library / MANIFEST_NAME, text + "\n")


def hash_files(paths: list[Path], extra: str = "") -> str:
    """SHA-256 over the contents of `paths` (in order) and an `extra` string."""
    digest = hashlib.sha256(extra.encode())
    for path in paths:
        digest.update(Path(path).name.encode())
        with open(path, "rb") as stream:
            for block in iter(lambda: stream.read(1 << 20), b""):
                digest.update(block)
    return digest.hexdigest()
