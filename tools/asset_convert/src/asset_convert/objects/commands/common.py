"""Options every object sub-command shares (library, jobs, CoACD, density, scale), the summary."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from asset_convert.errors import AssetConvertError
from asset_convert.objects.batch import Outcome
from asset_convert.objects.decompose import CollisionOptions
from asset_convert.objects.manifest import default_library
from asset_convert.objects.options import ConvertOptions

DEFAULTS = ConvertOptions()


def add_common_arguments(parser: argparse.ArgumentParser) -> None:
    """Add --out, --jobs, --threshold, --max-parts, --resolution, --density, --scale."""
    parser.add_argument(
        "--out",
        type=Path,
        default=None,
        help="object library folder (default: $ICUB_GRASP_ASSETS, else the user data dir)",
    )
    parser.add_argument("--jobs", type=int, default=1, help="objects converted in parallel")
    parser.add_argument(
        "--threshold",
        type=float,
        default=DEFAULTS.collision.threshold,
        help="CoACD concavity threshold, lower: tighter collision, slower (ycb: metres of "
        "concavity a part may fill, default 0.004; mesh, mso: CoACD's size-relative units)",
    )
    parser.add_argument(
        "--max-parts",
        type=int,
        default=DEFAULTS.collision.max_parts,
        help="most convex collision parts per object",
    )
    parser.add_argument(
        "--resolution",
        type=int,
        default=DEFAULTS.collision.resolution,
        help="CoACD pre-processing voxel resolution",
    )
    parser.add_argument(
        "--density",
        type=float,
        default=DEFAULTS.density,
        help="kg/m^3 for objects of unknown mass",
    )
    parser.add_argument(
        "--scale",
        type=float,
        default=None,
        help="metres per mesh unit (0.001: millimetres, 0.01: centimetres); default: judged from "
        "the mesh's size (a graspable object is 1-60 cm), refused where no unit or two fit",
    )


def options_from(args: argparse.Namespace, recompute_collision: bool = False) -> ConvertOptions:
    """The conversion options the flags ask for; a one-line error for out-of-range values."""
    if args.jobs < 1:
        raise AssetConvertError(f"--jobs {args.jobs}: must be at least 1")
    if not 0 < args.threshold < 1:
        raise AssetConvertError(f"--threshold {args.threshold}: must lie in (0, 1)")
    if args.max_parts < 1 and args.max_parts != -1:
        raise AssetConvertError(f"--max-parts {args.max_parts}: must be >= 1 (or -1: no cap)")
    if args.density <= 0:
        raise AssetConvertError(f"--density {args.density}: must be positive (kg/m^3)")
    collision = CollisionOptions(
        threshold=args.threshold, max_parts=args.max_parts, resolution=args.resolution
    )
    return ConvertOptions(
        collision=collision, density=args.density, recompute_collision=recompute_collision
    )


def scale_from(args: argparse.Namespace) -> float | None:
    """The --scale given (None: judge the units), a one-line error unless positive and finite."""
    if args.scale is not None and not (math.isfinite(args.scale) and args.scale > 0):
        raise AssetConvertError(
            f"--scale {args.scale}: must be a positive number (metres per unit)"
        )
    return args.scale


def library_from(args: argparse.Namespace) -> Path:
    """The library folder: --out, else the default (`$ICUB_GRASP_ASSETS`, else the data dir)."""
    if args.out is not None:
        return args.out.expanduser()
    return default_library()


def report(outcomes: list[Outcome], library: Path) -> int:
    """Where the library is and what changed (each object's line came as it finished); raise
    one line listing every object that failed, after the others were converted."""
    failed = [o for o in outcomes if o.error is not None]
    converted = sum(not o.skipped and o.error is None for o in outcomes)
    unchanged = sum(o.skipped for o in outcomes)
    tail = f", {len(failed)} failed" if failed else ""
    print(f"library: {library} ({converted} converted, {unchanged} unchanged{tail})")
    if len(outcomes) == 1 and failed:
        raise AssetConvertError(failed[0].error)
    if failed:
        listed = "; ".join(f"{o.name}: {o.error}" for o in failed)
        raise AssetConvertError(
            f"{len(failed)} of {len(outcomes)} objects failed (the others are in the library): "
            f"{listed}"
        )
    return 0
