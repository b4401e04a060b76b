"""Convert YCB objects (`<id>/google_16k/textured.obj`) into the object library."""

from __future__ import annotations

import argparse
from pathlib import Path

from asset_convert.objects import ycb_source
from asset_convert.objects.batch import run_jobs
from asset_convert.objects.commands.common import (
    add_common_arguments,
    library_from,
    options_from,
    print_summary,
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """SRC plus the shared object options."""
    parser.add_argument("src", type=Path, help="one YCB object folder or a folder of them")
    add_common_arguments(parser)


def run(args: argparse.Namespace) -> int:
    """Convert every object found under SRC."""
    options = options_from(args)
    jobs = ycb_source.jobs(args.src)
    library = library_from(args)
    print_summary(run_jobs(jobs, library, options, args.jobs), library)
    return 0
