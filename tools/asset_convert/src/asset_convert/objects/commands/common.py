"""Options every object sub-command shares (library, jobs, CoACD, density) and the summary line."""

from __future__ import annotations

import argparse
from pathlib import Path

from asset_convert.errors import AssetConvertError
from asset_convert.objects.batch import Outcome
from asset_convert.objects.decompose import CollisionOptions
from asset_convert.objects.options import ConvertOptions

DEFAULTS = ConvertOptions()


def add_common_arguments(parser: argparse.ArgumentParser) -> None:
    """Add --out, --jobs, --threshold, --max-parts, --resolution, --density."""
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


def library_from(args: argparse.Namespace) -> Path:
    """The library folder: --out, else the env's default (which reads $ICUB_GRASP_ASSETS)."""
    if args.out is not None:
        return args.out.expanduser()
    from icub_grasp_env.paths import assets_dir

    return assets_dir()


def print_summary(outcomes: list[Outcome], library: Path) -> None:
    """Where the library is and what changed (each object's line came as it finished)."""
    converted = sum(not o.skipped for o in outcomes)
    print(f"library: {library} ({converted} converted, {len(outcomes) - converted} unchanged)")
