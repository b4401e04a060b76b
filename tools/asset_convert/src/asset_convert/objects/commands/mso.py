"""Convert MuJoCo Scanned Objects models (`models/<name>/model.obj`) into the object library."""

from __future__ import annotations

import argparse
from pathlib import Path

from asset_convert.objects import mso_source
from asset_convert.objects.batch import run_jobs
from asset_convert.objects.commands.common import (
    add_common_arguments,
    library_from,
    options_from,
    report,
    scale_from,
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """SRC, --recompute-collision, plus the shared object options."""
    parser.add_argument("src", type=Path, help="an MSO `models` folder, its parent, or one model")
    parser.add_argument(
        "--recompute-collision",
        action="store_true",
        help="run CoACD instead of reusing the model_collision_*.obj parts",
    )
    add_common_arguments(parser)


def run(args: argparse.Namespace) -> int:
    """Convert every model found under SRC."""
    options = options_from(args, recompute_collision=args.recompute_collision)
    jobs = mso_source.jobs(args.src, scale_from(args))
    library = library_from(args)
    return report(run_jobs(jobs, library, options, args.jobs), library)
