"""The object library: where it lives (`default_library`) and its `manifest.json` (read it, and
commit an object folder + entry under a file lock). The env reads the library through these."""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

import platformdirs
from filelock import FileLock

from asset_convert.atomic import replace_folder, write_text
from asset_convert.errors import AssetConvertError

MANIFEST_NAME = "manifest.json"
LOCK_NAME = ".manifest.lock"
FORMAT_VERSION = 1
LIBRARY_ENV = "ICUB_GRASP_ASSETS"
APP_NAME = "icub_grasp"  # the platformdirs application the library's default folder belongs to


def default_library() -> Path:
    """The user's object library: `$ICUB_GRASP_ASSETS`, else `<user data dir>/objects`."""
    root = os.environ.get(LIBRARY_ENV)
    if root:
        return Path(root).expanduser()
    return Path(platformdirs.user_data_dir(APP_NAME)) / "objects"


def read_manifest(library: Path) -> dict[str, dict]:
    """The entries of `library` by object name (as stored: each entry is checked by its reader);
    empty when the library does not exist yet. A manifest that is no JSON object of this format
    is an error, so that no writer replaces a newer or foreign one."""
    path = Path(library) / MANIFEST_NAME
    if not path.is_file():
        return {}
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except ValueError as exc:  # bad JSON or bad UTF-8
        raise AssetConvertError(
            f"{path}: not a valid object manifest ({exc}); delete it and convert the objects again"
        ) from exc
    if not isinstance(data, dict) or not isinstance(data.get("objects"), dict):
        raise AssetConvertError(
            f'{path}: not an object manifest (no "objects" table); delete it and convert the '
            "objects again"
        )
    if data.get("format") != FORMAT_VERSION:
        raise AssetConvertError(
            f"{path}: manifest format {data.get('format')!r} is not the one this asset-convert "
            f"knows ({FORMAT_VERSION}); use the version that wrote it, or convert the objects "
            "into a new library"
        )
    return dict(data["objects"])


def model_path(library: Path, mjcf: object) -> Path | None:
    """The path an entry's `mjcf` names, resolved (links followed); None unless it is a string
    leading inside `library` (an entry must not reach out of it: `../../../etc/passwd`)."""
    if not isinstance(mjcf, str):
        return None
    root = Path(library).resolve()
    path = (root / mjcf).resolve()
    return path if path.is_relative_to(root) else None


def is_current(library: Path, name: str, source_hash: str, options_hash: str) -> bool:
    """True when `name` was converted from this very source with these options and is on disk."""
    entry = read_manifest(library).get(name)
    return (
        isinstance(entry, dict)
        and entry.get("source_hash") == source_hash
        and entry.get("options_hash") == options_hash
        and (path := model_path(library, entry.get("mjcf"))) is not None
        and path.is_file()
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
