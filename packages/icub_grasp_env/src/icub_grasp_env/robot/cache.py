"""The generated robot model on disk: built once per (source version, options, code) and reused.

The folder is `cache_dir()/robot/<key>/`; `<key>` hashes the icub-models and mujoco versions, the
build options and the source of the code that builds the model, so any change rebuilds it. A build
runs in a temporary sibling folder that is renamed into place; a file lock lets concurrent
processes (pytest-xdist workers) wait for one build instead of racing.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import tempfile
from pathlib import Path

import filelock
import mujoco

from icub_grasp_env.converter import URDF_CODE, AssetConvertError
from icub_grasp_env.errors import ModelBuildError
from icub_grasp_env.paths import cache_dir
from icub_grasp_env.robot import description, hand, icub, physics, spec_tables

BUILD_VERSION = 1
"""Bump to force a rebuild for a reason the key does not see."""

_BUILD_MODULES = (description, hand, icub, physics, spec_tables)


def _code_digest() -> str:
    """sha256 over the source files of the model builder and the URDF converter."""
    digest = hashlib.sha256()
    files = [Path(m.__file__) for m in _BUILD_MODULES] + sorted(URDF_CODE.glob("*.py"))
    for path in files:
        digest.update(path.read_bytes())
    return digest.hexdigest()


def cache_key() -> str:
    """Short hash of everything that decides the generated robot model."""
    record = {
        "build_version": BUILD_VERSION,
        "mujoco": mujoco.__version__,
        "options": icub.model_options(),
        "code": _code_digest(),
    }
    return hashlib.sha256(json.dumps(record, sort_keys=True).encode()).hexdigest()[:16]


def _build_into(final: Path) -> None:
    """Build the model in a temporary sibling of `final`, then rename it to `final`."""
    stage = Path(tempfile.mkdtemp(prefix=f".{final.name}.", suffix=".tmp", dir=final.parent))
    try:
        icub.build_robot(stage / "model")
        os.replace(stage / "model", final)
    except (AssetConvertError, ValueError) as exc:
        reason = str(exc).strip().splitlines()[0]
        raise ModelBuildError(f"building the iCub model failed: {reason}") from exc
    finally:
        shutil.rmtree(stage, ignore_errors=True)


def robot_mjcf_path() -> Path:
    """The robot-only MJCF (iCub body + articulated right hand), generated on first use."""
    final = cache_dir() / "robot" / cache_key()
    xml = final / "robot.xml"
    if xml.is_file():
        return xml
    final.parent.mkdir(parents=True, exist_ok=True)
    with filelock.FileLock(str(final) + ".lock"):
        if not xml.is_file():
            _build_into(final)
    return xml
