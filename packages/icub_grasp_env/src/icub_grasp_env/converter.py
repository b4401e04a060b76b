"""The env's one door to `asset_convert`: every name the env uses of the converter comes from here.

The converter owns the object library (its folder and its manifest format) and the conversions;
it never imports the env (tests/test_import_boundaries.py checks both directions).
"""

from __future__ import annotations

from pathlib import Path

import asset_convert.objects
import asset_convert.urdf
from asset_convert.atomic import atomic_file
from asset_convert.errors import AssetConvertError
from asset_convert.objects.manifest import (
    MANIFEST_NAME,
    default_library,
    is_current,
    model_path,
    read_manifest,
)
from asset_convert.objects.options import ConvertOptions
from asset_convert.objects.pipeline import convert_object
from asset_convert.objects.prepared import PreparedObject
from asset_convert.objects.ycb_table import BY_SHORT_NAME, YCB_VIDEO, YcbObject, short_name
from asset_convert.urdf import convert_urdf

URDF_CODE = Path(asset_convert.urdf.__file__).parent
"""The URDF converter's source folder: the robot model's cache key hashes it."""

OBJECTS_CODE = Path(asset_convert.objects.__file__).parent
"""The object pipeline's source folder: the built-in objects' definitions hash it."""

__all__ = [
    "BY_SHORT_NAME",
    "MANIFEST_NAME",
    "OBJECTS_CODE",
    "URDF_CODE",
    "YCB_VIDEO",
    "AssetConvertError",
    "ConvertOptions",
    "PreparedObject",
    "YcbObject",
    "atomic_file",
    "convert_object",
    "convert_urdf",
    "default_library",
    "is_current",
    "model_path",
    "read_manifest",
    "short_name",
]
