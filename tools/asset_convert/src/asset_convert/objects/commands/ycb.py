"""Convert YCB objects (`<id>/google_16k/textured.obj`) into the object library.

Scans get their own CoACD defaults (SCAN_COLLISION): --threshold is the depth of concavity a
collision part may keep, in metres (default 0.004: 4 mm on every object whatever its size, so the
bleach bottle's handle recess stays open), at most --max-parts 16 parts. The measurements behind
them are in tools/asset_convert/README.md (benchmarks/decomposition_fidelity.py).
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

from asset_convert.objects import ycb_source
from asset_convert.objects.batch import run_jobs
from asset_convert.objects.commands.common import (
    add_common_arguments,
    library_from,
    options_from,
    report,
    scale_from,
)
from asset_convert.objects.decompose import SCAN_COLLISION
from asset_convert.objects.options import ConvertOptions


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """SRC plus the shared object options, with the scan defaults for the CoACD ones."""
    parser.add_argument("src", type=Path, help="one YCB object folder or a folder of them")
    add_common_arguments(parser)
    parser.set_defaults(
        threshold=SCAN_COLLISION.threshold,
        max_parts=SCAN_COLLISION.max_parts,
        resolution=SCAN_COLLISION.resolution,
    )


def scan_options(args: argparse.Namespace) -> ConvertOptions:
    """The flags' options, their CoACD part on SCAN_COLLISION (threshold in metres)."""
    options = options_from(args)
    given = options.collision
    collision = replace(
        SCAN_COLLISION,
        threshold=given.threshold,
        max_parts=given.max_parts,
        resolution=given.resolution,
    )
    return replace(options, collision=collision)


def run(args: argparse.Namespace) -> int:
    """Convert every object found under SRC."""
    options = scan_options(args)
    jobs = ycb_source.jobs(args.src, scale_from(args))
    library = library_from(args)
    return report(run_jobs(jobs, library, options, args.jobs), library)
