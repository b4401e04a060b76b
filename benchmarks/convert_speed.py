"""Per-object conversion time, CoACD part count and collision / object volume for the YCB scans.

    python benchmarks/convert_speed.py [YCB_DIR] [--setting 0.1:8 0.05:16]

Each THRESHOLD:CAP setting converts every scan into a fresh temporary library; one line per object
(wall and CPU seconds: CPU is the fair figure on a shared machine) and a total per setting. This is
the measurement behind the CoACD defaults.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from asset_convert.objects import ycb_source
from asset_convert.objects.batch import run_job
from asset_convert.objects.decompose import CollisionOptions
from asset_convert.objects.manifest import read_manifest
from asset_convert.objects.options import ConvertOptions

DEFAULT_YCB = Path(__file__).resolve().parents[2] / "shared" / "data" / "ycb"
DEFAULTS = CollisionOptions()
ROW = "{:<20} {:>6} {:>4} {:>5} {:>6} {:>7} {:>7}"


def main() -> None:
    """Convert the scans under each requested CoACD setting and print the figures."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("ycb_dir", type=Path, nargs="?", default=DEFAULT_YCB)
    parser.add_argument(
        "--setting",
        nargs="+",
        default=[f"{DEFAULTS.threshold}:{DEFAULTS.max_parts}"],
        help="CoACD THRESHOLD:CAP pairs to measure",
    )
    parser.add_argument("--resolution", type=int, default=DEFAULTS.resolution)
    args = parser.parse_args()
    jobs = ycb_source.jobs(args.ycb_dir)
    print(ROW.format("object", "thresh", "cap", "parts", "ratio", "wall_s", "cpu_s"))
    for setting in args.setting:
        threshold, cap = float(setting.split(":")[0]), int(setting.split(":")[1])
        collision = CollisionOptions(threshold=threshold, max_parts=cap, resolution=args.resolution)
        options = ConvertOptions(collision=collision)
        total_wall = total_cpu = 0.0
        with tempfile.TemporaryDirectory() as tmp:
            for job in jobs:
                wall, cpu = time.perf_counter(), time.process_time()
                outcome = run_job(job, Path(tmp), options)
                wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
                total_wall, total_cpu = total_wall + wall, total_cpu + cpu
                entry = read_manifest(Path(tmp))[job.name]
                ratio = entry["collision_volume"] / entry["volume"]
                cells = (f"{ratio:.3f}", f"{wall:.1f}", f"{cpu:.1f}")
                print(ROW.format(job.name, threshold, cap, outcome.parts, *cells), flush=True)
        print(ROW.format("total", threshold, cap, "", "", f"{total_wall:.1f}", f"{total_cpu:.1f}"))


if __name__ == "__main__":
    main()
