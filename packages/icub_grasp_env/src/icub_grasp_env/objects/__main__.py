"""List the objects `gym.make("ICubGrasp-v0", obj=...)` accepts: named sets, then each object,
then what is wrong with the library's entries that cannot be used (one line each, exit 1).

python -m icub_grasp_env.objects [--all]
"""

from __future__ import annotations

import argparse
import logging
import sys

from icub_grasp_env.converter import default_library
from icub_grasp_env.objects import library
from icub_grasp_env.objects.library import list_objects, object_sets, resolve, user_library


def main(argv: list[str] | None = None) -> int:
    """Print the sets and, per paper or library object, what it resolves to (scan or proxy);
    then each unusable entry (or an unreadable manifest) on stderr, exit status 1 if any."""
    p = argparse.ArgumentParser(prog="python -m icub_grasp_env.objects", description=__doc__)
    p.add_argument("--all", action="store_true", help="list the 128 procedural shapes one by one")
    args = p.parse_args(argv)
    level = library.logger.level
    library.logger.setLevel(logging.ERROR)  # the source column and the lines below say it all
    try:
        return _listing(args.all)
    finally:
        library.logger.setLevel(level)


def _listing(every: bool) -> int:
    """The listing of `main` (`every`: the procedural shapes one by one too)."""
    sets = object_sets()
    print(f"library: {default_library()} ($ICUB_GRASP_ASSETS; asset-convert adds to it)")
    for name, members in sets.items():
        print(f"set {name!r}: {len(members)} objects")
    procedural = set(sets["procedural"])
    for name in list_objects():
        if name in procedural and not every:
            continue
        asset = resolve(name)
        print(f"  {name:<24} {asset.source:<10} {asset.mass:.3f} kg  {asset.mjcf_path}")
    if not every:
        print(f"  ... and {len(procedural)} procedural shapes {min(procedural)}..{max(procedural)}")
    problems = user_library().messages()
    for message in problems:
        print(f"unusable: {message}", file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    raise SystemExit(main())
