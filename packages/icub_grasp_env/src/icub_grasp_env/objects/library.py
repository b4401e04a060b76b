"""List and resolve objects: the user's converted library first, then the built-in objects."""

from __future__ import annotations

import difflib
import logging
from pathlib import Path

from asset_convert.errors import AssetConvertError
from asset_convert.objects.manifest import read_manifest
from asset_convert.objects.ycb_table import YCB_VIDEO, short_name

from icub_grasp_env.errors import ObjectLibraryError, UnknownObjectError
from icub_grasp_env.objects.asset import ObjectAsset
from icub_grasp_env.objects.builtin import builtin_library, ensure_builtin, is_builtin
from icub_grasp_env.objects.file_asset import file_asset
from icub_grasp_env.objects.procedural import procedural_names
from icub_grasp_env.objects.proxies import PROXY_NAMES
from icub_grasp_env.paths import assets_dir

logger = logging.getLogger(__name__)
_announced: set[str] = set()  # scan-or-proxy choices already logged (their messages)


def user_entries() -> dict[str, dict]:
    """The entries of the user's library ($ICUB_GRASP_ASSETS or the data dir); empty if none."""
    try:
        return read_manifest(assets_dir())
    except AssetConvertError as exc:
        raise ObjectLibraryError(str(exc)) from exc


def object_sets() -> dict[str, list[str]]:
    """Named object sets: the paper's seven, the procedural set, and the user's library."""
    return {
        "ycb_video": [row.short_name for row in YCB_VIDEO],
        "procedural": procedural_names(),
        "library": sorted(user_entries()),
    }


def list_objects() -> list[str]:
    """Every name `resolve` accepts (besides full YCB ids and MJCF paths)."""
    return sorted(set(user_entries()) | set(PROXY_NAMES) | set(procedural_names()))


def _find_user(name: str, entries: dict[str, dict]) -> dict | None:
    """The user's entry called `name`, or whose id or short name it is."""
    if name in entries:
        return entries[name]
    short = short_name(name)
    return next((e for e in entries.values() if name == e.get("id") or short == e["name"]), None)


def _announce(text: str, level: int) -> None:
    """Log once per process which model a paper object resolved to."""
    if text not in _announced:
        _announced.add(text)
        logger.log(level, text)


def resolve(name_or_path: str | Path) -> ObjectAsset:
    """The object called `name_or_path` (library name, full YCB id, short name, or .xml path)."""
    text = str(name_or_path)
    if text.endswith(".xml"):
        return file_asset(Path(text))
    entries = user_entries()
    entry = _find_user(text, entries)
    short = short_name(text)
    if entry is not None:
        if entry["name"] in PROXY_NAMES:
            _announce(
                f"{entry['name']}: using the converted model in {assets_dir()}",
                logging.INFO,
            )
        return ObjectAsset.from_entry(assets_dir(), entry)
    if is_builtin(short):
        if short in PROXY_NAMES:
            _announce(
                f"{short}: no converted scan in {assets_dir()}; using the built-in "
                "shape proxy (asset-convert ycb <YCB folder> adds the scan)",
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
    raise UnknownObjectError(f"unknown object {text!r}; {hint}")
