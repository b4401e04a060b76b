"""Physical credibility of ICubGrasp-v0 under the scripted grasp, per object.

For each object, seeded episodes of the scripted demonstration (`DemonstrationPolicy`) print:
lift success; fingertip penetration into the object (max, and the mean of each episode's max, mm);
peak total hand-object normal force (N); peak penetration of the arm's collision capsules into
the table (mm); gaze error, the object centre's distance from the head-camera image centre as a
fraction of the image half-width (at reset, and the max over the episode); the superquadric centre
error (mm). The object centre is its centre of mass.

Objects: the seven paper proxies, and the seven converted scans where `--library` holds them
(`asset-convert ycb <YCB folder> --out DIR`). `--planner vgn` starts the episodes from VGN's grasp
poses (weights: `--vgn-weights PATH`, else $ICUB_GRASP_VGN_WEIGHTS, else
../shared/data/vgn/vgn_conv.pth beside the repository); a placement where it finds no reachable
grasp in the env's 10 tries counts as a failed episode ("no start").
Run: python benchmarks/grasp_physics.py [--seeds 50] [--seed0 0] [--library DIR [--scans-only]]
[--objects ...] [--planner superquadrics|vgn [--vgn-weights PATH]]
"""

from __future__ import annotations

import argparse
import math
import os
import tempfile
import time

os.environ.setdefault("MUJOCO_GL", "egl")

import gymnasium as gym
import mujoco
import numpy as np
from icub_grasp_env.demonstrations import DemonstrationPolicy
from icub_grasp_env.errors import PlanningError, UnknownObjectError
from icub_grasp_env.objects import resolve
from icub_grasp_env.objects.proxies import PROXY_NAMES
from icub_grasp_env.registration import register_all

PAPER_OBJECTS = tuple(PROXY_NAMES)  # the seven paper objects
ARM_BODIES = ("chest", "r_shoulder_3", "r_forearm", "r_wrist_1")
MAX_STEPS = 800  # the demonstration lifts by step ~605
HEAD_IMAGE_ASPECT = 640 / 480
SHARED_VGN_WEIGHTS = os.path.join(
    os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
    "shared",
    "data",
    "vgn",
    "vgn_conv.pth",
)


class Probe:
    """Reads one scene's contacts and camera: penetrations, normal forces, gaze error."""

    def __init__(self, env):
        task = env.unwrapped
        model, ids = task.model, task.scene.ids
        self.model, self.task = model, task
        self.body_of = model.geom_bodyid.copy()
        self.object_body = ids.object_body
        self.tips = np.zeros(model.ngeom, bool)
        self.tips[ids.fingertip_geoms] = True
        self.arm = np.isin(self.body_of, [model.body(b).id for b in ARM_BODIES if _has(model, b)])
        self.arm &= model.geom_contype != 0
        self.table = ids.table_geom
        self.camera = ids.head_camera
        tan_y = math.tan(math.radians(model.cam_fovy[self.camera]) / 2)
        self.tan = np.array([tan_y * HEAD_IMAGE_ASPECT, tan_y])
        self.force = np.zeros(6)

    def contacts(self, data) -> tuple[float, float, float]:
        """Deepest fingertip-object and arm-table penetration (m), total hand-object force (N)."""
        if data.ncon == 0:
            return 0.0, 0.0, 0.0
        geom = data.contact.geom
        dist = data.contact.dist
        bodies = self.body_of[geom]
        on_object = bodies == self.object_body
        robot = (bodies != 0) & ~on_object
        hand_object = (on_object[:, 0] & robot[:, 1]) | (on_object[:, 1] & robot[:, 0])
        tip = hand_object & self.tips[geom].any(axis=1)
        arm_table = self.arm[geom].any(axis=1) & (geom == self.table).any(axis=1)
        total = 0.0
        for i in np.flatnonzero(hand_object):
            mujoco.mj_contactForce(self.model, data, int(i), self.force)
            total += self.force[0]
        tip_pen = float(-dist[tip].min()) if tip.any() else 0.0
        arm_pen = float(-dist[arm_table].min()) if arm_table.any() else 0.0
        return max(tip_pen, 0.0), max(arm_pen, 0.0), total

    def gaze_error(self, data) -> float:
        """The object centre's image offset from the centre, over the half-width (larger axis)."""
        rot = data.cam_xmat[self.camera].reshape(3, 3)
        local = rot.T @ (data.xipos[self.object_body] - data.cam_xpos[self.camera])
        depth = max(-local[2], 1e-9)
        return float(np.max(np.abs(local[:2] / depth) / self.tan))


def _has(model, body: str) -> bool:
    return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, body) >= 0


def episode(env, probe: Probe, seed: int) -> dict[str, float] | None:
    """One scripted episode's figures; None when the planner gave no reachable grasp."""
    try:
        obs, _ = env.reset(seed=seed)
    except PlanningError:
        return None
    task, data = env.unwrapped, env.unwrapped.data
    centre_error = float(np.linalg.norm(task.episode_start.center - data.xipos[probe.object_body]))
    gaze_reset = probe.gaze_error(data)
    policy = DemonstrationPolicy()
    policy.reset(env)
    tip_pen = arm_pen = force = 0.0
    gaze_max = gaze_reset
    info = {"termination": None}
    for _ in range(MAX_STEPS):
        obs, _, terminated, truncated, info = env.step(policy.act(obs))
        tip, arm, total = probe.contacts(data)
        tip_pen, arm_pen, force = max(tip_pen, tip), max(arm_pen, arm), max(force, total)
        gaze_max = max(gaze_max, probe.gaze_error(data))
        if terminated or truncated:
            break
    return {
        "success": float(info["termination"] == "success"),
        "tip_pen": tip_pen * 1000,
        "force": force,
        "arm_pen": arm_pen * 1000,
        "gaze_reset": gaze_reset,
        "gaze_max": gaze_max,
        "centre_error": centre_error * 1000,
    }


def run_object(
    name: str, library: str, seeds: range, planner: dict[str, str]
) -> tuple[str, list[dict[str, float] | None]]:
    """All episodes of one object, resolved in `library` (an empty folder gives the proxy)."""
    os.environ["ICUB_GRASP_ASSETS"] = library
    asset = resolve(name)
    env = gym.make(  # the checker breaks on a first reset that raises (no grasp)
        "ICubGrasp-v0", obj=name, max_episode_steps=MAX_STEPS, disable_env_checker=True, **planner
    )
    probe = Probe(env)
    rows = [episode(env, probe, seed) for seed in seeds]
    env.close()
    return f"{name} ({asset.source})", rows


HEADER = (
    f"{'object':<30} {'lift':>5} {'tip pen max':>11} {'mean':>5} {'peak F':>7} {'arm-table':>9} "
    f"{'gaze reset':>10} {'gaze max':>8} {'centre err':>10} {'p95':>5} {'no start':>8}"
)


def summary(label: str, all_rows: list[dict[str, float] | None]) -> str:
    """One table line: the lift share over all episodes, the rest over those that started."""
    rows = [r for r in all_rows if r is not None]
    lift = sum(r["success"] for r in rows) / len(all_rows)
    if not rows:
        return f"{label:<30} {lift:>5.2f} {'(no episode started)':>75} {len(all_rows):>8d}"
    col = {key: np.array([r[key] for r in rows]) for key in rows[0]}
    for key in ("gaze_reset", "gaze_max"):  # 99: off-screen (behind the camera)
        col[key] = np.minimum(col[key], 99.0)
    return (
        f"{label:<30} {lift:>5.2f} {col['tip_pen'].max():>9.2f}mm "
        f"{col['tip_pen'].mean():>5.2f} {col['force'].max():>6.1f}N {col['arm_pen'].max():>7.2f}mm "
        f"{np.median(col['gaze_reset']):>5.2f}/{col['gaze_reset'].max():<4.2f} "
        f"{col['gaze_max'].max():>8.2f} {np.median(col['centre_error']):>8.1f}mm "
        f"{np.quantile(col['centre_error'], 0.95):>5.1f} {len(all_rows) - len(rows):>8d}"
    )


def main() -> None:
    """Print the table."""
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    parser.add_argument("--seeds", type=int, default=50, help="episodes per object")
    parser.add_argument("--seed0", type=int, default=0, help="first seed")
    parser.add_argument("--library", default=None, help="object library holding the scans")
    parser.add_argument("--objects", nargs="+", default=list(PAPER_OBJECTS))
    parser.add_argument(
        "--scans-only", action="store_true", help="skip the proxies (with --library)"
    )
    parser.add_argument("--planner", choices=("superquadrics", "vgn"), default="superquadrics")
    parser.add_argument("--vgn-weights", default=None, help="VGN's vgn_conv.pth (--planner vgn)")
    args = parser.parse_args()
    if args.seeds < 1:
        parser.error(f"--seeds is {args.seeds}; give 1 or more")
    if args.library is not None and not os.path.isfile(os.path.join(args.library, "manifest.json")):
        parser.error(
            f"--library {args.library} holds no manifest.json; give the folder that "
            "`asset-convert ycb <YCB folder> --out DIR` wrote"
        )
    if args.scans_only and args.library is None:
        parser.error("--scans-only needs --library")
    for name in args.objects:
        try:
            resolve(name)
        except UnknownObjectError as error:
            parser.error(str(error))
    planner = {}
    if args.planner == "vgn":
        weights = args.vgn_weights or os.environ.get("ICUB_GRASP_VGN_WEIGHTS") or SHARED_VGN_WEIGHTS
        planner = {"grasp_planner": "vgn", "vgn_weights": weights}
    elif args.vgn_weights is not None:
        parser.error("--vgn-weights needs --planner vgn")
    register_all()
    seeds = range(args.seed0, args.seed0 + args.seeds)
    print(
        f"{args.seeds} scripted episodes per object, seeds {seeds.start}..{seeds.stop - 1}, "
        f"grasp planner {args.planner}"
    )
    print(
        "gaze: median/max at reset, max over the episode (fractions of the half-width); "
        "centre err: median and 95th percentile"
    )
    print(HEADER)
    with tempfile.TemporaryDirectory() as empty:
        libraries = [] if args.scans_only else [empty]
        libraries += [args.library] if args.library else []
        for library in libraries:
            for name in args.objects:
                start = time.perf_counter()
                label, rows = run_object(name, library, seeds, planner)
                line = summary(label, rows)
                print(f"{line}  ({time.perf_counter() - start:.0f} s)", flush=True)


if __name__ == "__main__":
    main()
