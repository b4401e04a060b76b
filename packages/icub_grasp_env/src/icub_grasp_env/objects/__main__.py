"""List the objects `gym.make("ICubGrasp-v0", obj=...)` accepts: named sets, then each object.

python -m icub_grasp_env.objects [--all]
"""

from __future__ import annotations

import argparse
import logging

from icub_grasp_env.objects import library
from icub_grasp_env.objects.library import list_objects, object_sets, resolve
from icub_grasp_env.paths import assets_dir


def main(argv: list[str] | None = None) -> int:
    """Print the sets and, per paper or library object, what it resolves to (scan or proxy)."""
    p = argparse.ArgumentParser(prog="python -m icub_grasp_env.objects", description=__doc__)
    p.add_argument("--all", action="store_true", help="list the 128 procedural shapes one by one")
    args = p.parse_args(argv)
    library.logger.setLevel(logging.ERROR)  # the source column says scan or proxy already
    sets = object_sets()
    print(f"library: {assets_dir()} ($ICUB_GRASP_ASSETS; asset-convert adds to it)")
    for name, members in sets.items():
        print(f"set {name!r}: {len(members)} objects")
    procedural = set(sets["procedural"])
    for name in list_objects():
        if name in procedural and not args.all:
            continue
        asset = resolve(name)
        print(f"  {name:<24} {asset.source:<10} {asset.mass:.3f} kg  {asset.mjcf_path}")
    if not args.all:
        print(f"  ... and {len(procedural)} procedural shapes {min(procedural)}..{max(procedural)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
