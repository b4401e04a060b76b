"""Reading a URDF file with yourdfpy, turning every failure into a one-line error."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import yourdfpy

from asset_convert.errors import AssetConvertError


def _first_line(exc: Exception) -> str:
    """The first line of an exception's message, or its type name when it has none."""
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


def load_urdf(path: Path) -> yourdfpy.Robot:
    """The parsed robot description of `path` (meshes not loaded); raises on a missing/bad file."""
    if not path.is_file():
        raise AssetConvertError(f"URDF file not found: {path}; check the path")
    fix = "check it is a valid URDF XML file"
    try:  # strict XML first: yourdfpy silently recovers from broken XML
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise AssetConvertError(f"cannot parse URDF {path}: {_first_line(exc)}; {fix}") from exc
    if root.tag != "robot":
        raise AssetConvertError(f"cannot parse URDF {path}: root element <{root.tag}>; {fix}")
    try:
        urdf = yourdfpy.URDF.load(str(path), build_scene_graph=False, load_meshes=False)
    except Exception as exc:  # yourdfpy raises assorted types for malformed elements
        raise AssetConvertError(f"cannot parse URDF {path}: {_first_line(exc)}; {fix}") from exc
    if not urdf.robot.links:
        raise AssetConvertError(f"cannot parse URDF {path}: no <link> element; {fix}")
    return urdf.robot
