"""Built-in objects (proxies, procedural set), made on first use through the conversion pipeline."""

from __future__ import annotations

import hashlib
from dataclasses import asdict
from functools import cache
from pathlib import Path

from filelock import FileLock

from icub_grasp_env.converter import (
    OBJECTS_CODE,
    ConvertOptions,
    PreparedObject,
    convert_object,
    is_current,
    read_manifest,
)
from icub_grasp_env.objects.procedural import is_procedural, procedural_mesh, procedural_shape
from icub_grasp_env.objects.proxies import PROXY_NAMES, proxy_mesh, proxy_row
from icub_grasp_env.paths import cache_dir

BUILTIN_VERSION = 1  # bump when a built-in shape changes
OPTIONS = ConvertOptions()
PROXY_RGBA = (0.8, 0.55, 0.2, 1.0)
PROCEDURAL_RGBA = (0.3, 0.55, 0.8, 1.0)


def builtin_library() -> Path:
    """The cache folder holding the built-in objects of this version."""
    path = cache_dir() / "objects" / f"builtin-v{BUILTIN_VERSION}"
    path.mkdir(parents=True, exist_ok=True)
    return path


def is_builtin(name: str) -> bool:
    """True for a proxy short name or a procedural name."""
    return name in PROXY_NAMES or is_procedural(name)


@cache
def _code_digest() -> str:
    """sha256 over the sources of the conversion pipeline and the built-in shape generators, so a
    changed pipeline (collision, resting poses) rebuilds cached objects instead of reusing them."""
    digest = hashlib.sha256()
    for package in (OBJECTS_CODE, Path(__file__).parent):
        for path in sorted(package.rglob("*.py")):
            digest.update(path.read_bytes())
    return digest.hexdigest()


def _definition(name: str) -> str:
    """The hash of everything that defines built-in `name` (its row or draw, and the code)."""
    row = asdict(proxy_row(name)) if name in PROXY_NAMES else asdict(procedural_shape(name))
    key = f"builtin-v{BUILTIN_VERSION}:{_code_digest()}:{row!r}"
    return hashlib.sha256(key.encode()).hexdigest()


def _prepared(name: str) -> PreparedObject:
    """Built-in object `name` ready for the pipeline."""
    if name in PROXY_NAMES:
        row = proxy_row(name)
        return PreparedObject(
            name=name,
            object_id=row.object_id,
            source="proxy",
            mesh=proxy_mesh(name),
            mass=row.mass,
            origin=f"built-in proxy of {row.object_id}",
            rgba=PROXY_RGBA,
            graspable_up=row.graspable_up,
        )
    shape = procedural_shape(name)
    return PreparedObject(
        name=name,
        object_id=name,
        source="procedural",
        mesh=procedural_mesh(shape),
        mass=shape.mass,
        origin=f"procedural {shape.kind}",
        rgba=PROCEDURAL_RGBA,
    )


def ensure_builtin(name: str) -> dict:
    """The manifest entry of built-in `name`, generating it first if this cache lacks it."""
    library = builtin_library()
    with FileLock(str(library / f".{name}.build.lock")):
        source_hash = _definition(name)
        if not is_current(library, name, source_hash, OPTIONS.digest()):
            convert_object(_prepared(name), OPTIONS, library, source_hash)
        return read_manifest(library)[name]
