"""List and resolve objects: the user's converted library first, then the built-in objects.

The user's manifest is read leniently: an entry that fails its checks (`entry_check`) is left
out of the listing and named, one line each, in the warnings and by `python -m
icub_grasp_env.objects`; resolving it raises that line. A manifest that cannot be read at all
hides the user's objects only: the built-in ones (the paper proxies, the procedural set) come
from their own cache and resolve as before, with a warning.
"""

from __future__ import annotations

import difflib
import logging
from dataclasses import dataclass, field
from pathlib import Path

from icub_grasp_env.converter import (
    MANIFEST_NAME,
    YCB_VIDEO,
    AssetConvertError,
    default_library,
    read_manifest,
    short_name,
)
from icub_grasp_env.errors import ObjectLibraryError, UnknownObjectError
from icub_grasp_env.objects.asset import ObjectAsset
from icub_grasp_env.objects.builtin import builtin_library, ensure_builtin, is_builtin
from icub_grasp_env.objects.entry_check import entry_problem
from icub_grasp_env.objects.file_asset import file_asset
from icub_grasp_env.objects.procedural import procedural_names
from icub_grasp_env.objects.proxies import PROXY_NAMES

logger = logging.getLogger(__name__)
_announced: set[str] = set()  # messages already logged (proxy choices, library problems)


@dataclass(frozen=True)
class UserLibrary:
    """The user's library as read now: the usable objects and what is wrong with the rest."""

    assets: dict[str, ObjectAsset] = field(default_factory=dict)
    problems: dict[str, str] = field(default_factory=dict)  # entry name -> one-line message
    error: str | None = None  # why the manifest as a whole cannot be read

    def messages(self) -> list[str]:
        """Every problem, one line each: the manifest's, else each bad entry's."""
        return [self.error] if self.error else [self.problems[k] for k in sorted(self.problems)]


def user_library() -> UserLibrary:
    """The user's library ($ICUB_GRASP_ASSETS or the data dir), each entry checked; its problems
    are logged once per process as warnings."""
    library = default_library()
    try:
        entries = read_manifest(library)
    except AssetConvertError as exc:
        found = UserLibrary(error=str(exc))
    else:
        assets, problems = {}, {}
        for key, entry in entries.items():
            problem = entry_problem(library, key, entry)
            if problem is None:
                assets[key] = ObjectAsset.from_entry(library, entry)
            else:
                problems[key] = (
                    f"{library / MANIFEST_NAME}: object {key!r}: {problem}; fix or remove the "
                    "entry, or convert the object again"
                )
        found = UserLibrary(assets, problems)
    for message in found.messages():
        _announce(message, logging.WARNING)
    return found


def object_sets() -> dict[str, list[str]]:
    """Named object sets: the paper's seven, the procedural set, and the user's usable objects."""
    return {
        "ycb_video": [row.short_name for row in YCB_VIDEO],
        "procedural": procedural_names(),
        "library": sorted(user_library().assets),
    }


def list_objects() -> list[str]:
    """Every name `resolve` accepts (besides full YCB ids and MJCF paths)."""
    return sorted(set(user_library().assets) | set(PROXY_NAMES) | set(procedural_names()))


def _find_user(name: str, found: UserLibrary) -> str | None:
    """The user's entry called `name`, or whose id or short name it is (usable or not)."""
    short = short_name(name)
    for key in (name, short):
        if key in found.assets or key in found.problems:
            return key
    return next((k for k, a in found.assets.items() if a.object_id == name), None)


def _announce(text: str, level: int) -> None:
    """Log `text` once per process (a library problem, the model a paper object resolved to)."""
    if text not in _announced:
        _announced.add(text)
        logger.log(level, text)


def resolve(name_or_path: str | Path) -> ObjectAsset:
    """The object called `name_or_path` (library name, full YCB id, short name, or .xml path)."""
    text = str(name_or_path)
    if text.endswith(".xml"):
        return file_asset(Path(text))
    found = user_library()
    key = _find_user(text, found)
    short = short_name(text)
    if key in found.problems:
        raise ObjectLibraryError(found.problems[key])
    if key is not None:
        if key in PROXY_NAMES:
            _announce(f"{key}: using the converted model in {default_library()}", logging.INFO)
        return found.assets[key]
    if is_builtin(short):
        if short in PROXY_NAMES:
            reason = (
                f"the library's manifest in {default_library()} cannot be read"
                if found.error
                else f"no converted scan in {default_library()}"
            )
            _announce(
                f"{short}: {reason}; using the built-in shape proxy (asset-convert ycb <YCB "
                "folder> adds the scan)",
                logging.WARNING,
            )
        return ObjectAsset.from_entry(builtin_library(), ensure_builtin(short))
    known = list_objects() + [row.object_id for row in YCB_VIDEO]
    close = difflib.get_close_matches(text, known, n=5, cutoff=0.5)
    hint = (
        f"close matches: {', '.join(close)}"
        if close
        else "`python -m icub_grasp_env.objects` lists the known ones"
    )
    if found.error:
        raise ObjectLibraryError(f"unknown object {text!r}; {hint}; and {found.error}")
    raise UnknownObjectError(f"unknown object {text!r}; {hint}")
