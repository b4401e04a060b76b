"""Convert a URDF robot (package:// meshes, icub-models) into a MuJoCo MJCF model folder.

Writes DIR/robot.xml (robot only, fixed root), DIR/assets/*.stl, DIR/README.md (how it was made)
and DIR/LICENSE when the source has one. Example:

  asset-convert urdf model.urdf --out icub --drop l_hip_pitch r_hip_pitch --max-faces 20000
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from asset_convert.urdf.convert import convert_urdf


def _package(text: str) -> tuple[str, Path]:
    """Parse one `NAME=DIR` package mapping."""
    name, sep, folder = text.partition("=")
    if not sep or not name or not folder:
        raise argparse.ArgumentTypeError(f"expected NAME=DIR, got {text!r}")
    return name, Path(folder)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Declare the options of `asset-convert urdf`."""
    parser.formatter_class = argparse.RawDescriptionHelpFormatter
    parser.add_argument("urdf", type=Path, help="the robot's URDF file")
    parser.add_argument(
        "--out",
        type=Path,
        required=True,
        metavar="DIR",
        help="output folder (must not exist unless --overwrite)",
    )
    parser.add_argument(
        "--weld",
        nargs="+",
        action="extend",
        default=[],
        metavar="JOINT",
        help="joints made rigid: the child link stays, without a joint",
    )
    parser.add_argument(
        "--drop",
        nargs="+",
        action="extend",
        default=[],
        metavar="JOINT",
        help="joints removed together with their whole child subtree",
    )
    parser.add_argument(
        "--max-faces",
        type=int,
        default=None,
        metavar="N",
        help="decimate meshes to about N faces in total (default: keep all)",
    )
    parser.add_argument(
        "--package",
        type=_package,
        action="append",
        default=[],
        metavar="NAME=DIR",
        help="folder of a package:// package (repeatable); icub-models and "
        "folders above the URDF are searched by default",
    )
    parser.add_argument(
        "--floating",
        action="store_true",
        help="give the root a free joint (default: root fixed to the world)",
    )
    parser.add_argument(
        "--no-sites", action="store_true", help="do not keep fixed frames without geometry as sites"
    )
    parser.add_argument("--overwrite", action="store_true", help="replace an existing DIR")


def run(args: argparse.Namespace) -> int:
    """Convert, print where the model went and every warning; errors propagate as one line."""
    result = convert_urdf(
        args.urdf,
        args.out,
        weld=args.weld,
        drop=args.drop,
        fixed_root=not args.floating,
        max_faces=args.max_faces,
        package_dirs=dict(args.package),
        sites_for_fixed_frames=not args.no_sites,
        overwrite=args.overwrite,
        progress=sys.stderr.isatty(),
    )
    for warning in result.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    print(
        f"wrote {result.mjcf_path}: {len(result.joints)} joints, {len(result.bodies)} bodies, "
        f"mesh faces {result.num_faces_in} -> {result.num_faces_out}"
    )
    return 0
