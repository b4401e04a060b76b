"""Convert one mesh file (obj, stl, ply, glb) into the object library under a given name."""

from __future__ import annotations

import argparse
from pathlib import Path

from asset_convert.objects import mesh_source
from asset_convert.objects.batch import run_jobs
from asset_convert.objects.commands.common import (
    add_common_arguments,
    library_from,
    options_from,
    report,
    scale_from,
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """FILE, --name, --mass, plus the shared object options."""
    parser.add_argument(
        "file", type=Path, help="the mesh file (units judged from its size, or --scale)"
    )
    parser.add_argument("--name", required=True, help="the object's name in the library")
    parser.add_argument("--mass", type=float, default=None, help="kg (default: density x volume)")
    add_common_arguments(parser)


def run(args: argparse.Namespace) -> int:
    """Convert the one mesh."""
    options = options_from(args)
    jobs = mesh_source.jobs(args.file, args.name, args.mass, scale_from(args))
    library = library_from(args)
    return report(run_jobs(jobs, library, options, args.jobs), library)
