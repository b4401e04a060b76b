"""The VGN grasp planner (Breyer et al., CoRL 2020): a TSDF of the scene, VGN's network, and the
detected parallel-jaw grasps as iCub hand poses (docs/task.md section 3).

Per reset: the head camera's depth (object and table pixels; the robot's are dropped) is fused
into a 0.3 m TSDF cube of 40^3 voxels laid out as in VGN's training scenes (the table 5 cm above
the cube's floor, the cube centred on the bounding box of the head camera's segmented object
cloud; `planning.tsdf`). VGN's network predicts grasp quality, orientation and width per voxel
(`planning.vgn_net`) and VGN's detection gives the parallel-jaw grasps above quality 0.5, its
local maxima first, then its grid of every second voxel (`planning.vgn_detect`). Top grasps
are offered first turned about their closing axis (`with_rolls`), then every jaw, turns
included, is moved along its plates towards the cloud's centre (`centred`). Each grasp becomes
two hand poses (`planning.jaw_to_hand`: palm towards the object, the thumb opposing the fingers
across the jaw); those the right arm all but never reaches are skipped
(`within_reach`). The jaws are then ranked (`jaw_costs`, VGN's order among equals): those whose
surface point lies more than HEIGHT_ALLOWANCE above the cloud's centre after the lower ones
(`height_excess`), and those approached along +y, the right hand reaching over to the object's
far side, last (`reaches_across`); the first `max_candidates` clear poses of distinct
orientations go to the reset, which runs the same IK and pregrasp steps as for superquadrics and
takes the first pose the arm reaches.

Choices against VGN's defaults, each measured on the six proxies VGN grasps (20 seeded
single-placement resets each; the right arm reaches few of VGN's orientations): a quality
threshold below VGN's 0.9 (with 0.9, 1 to 16 of 20 resets per proxy found a reachable grasp, the
bleach bottle 1), and the grid grasps (without them, 1 to 15 of 20); with both at the authors'
adapter's 0.7, 20 of 20 on each. The threshold is 0.5: at 0.7 few level grasps of the tall
bottles remain, and most of what the arm then reaches are top grasps, which drop them (all 8 of
the bleach bottle's in 30 episodes). Scripted lifts of 30 episodes per proxy, seeds 100-129, at
0.5 against 0.7: sugar box 17 / 16, soup can 21 / 20, mustard bottle 17 / 14, pudding box 23 /
23, potted meat can 11 / 10, bleach bottle 11 / 8, drill 1 / 1. Ranking also the poses whose
palm lies 3 cm or more below the cloud's centre first (as the superquadric grasps that lift)
lifted the bleach bottle 13 and the mustard bottle 18 but the soup can 15, and on seeds 0-49
(measured once, before that soup figure) the soup can 0.40 and the pudding box 0.56, so it is not
used.

Ranking (scripted lifts of 25 episodes, seeds 100-124, benchmarks/grasp_physics.py's episode):
in VGN's order the mustard bottle / potted meat can / bleach bottle / drill / soup can lifted
2 / 9 / 2 / 3 / 12: VGN's best grasps of the tall bottles hold their necks and caps, and 35 of
the 36 grasps approached along +y (the hand reaching across the object) dropped it. The height
rule alone gave 4 / 9 / 4 / 3; with the +y grasps last, 9 / 9 / 5 / 3 / 16. Ranking also by the
distance of the cloud's centre from the jaw's line gave 12 / 17 / 4 / 0 / 4 (centred top grasps:
good on the box, bad on the can), so it is not used. The drill's head-camera cloud is mostly its
top body (centre 16-17 cm up), so nearly all its grasps are top grasps and neither rule moves it.

Centring and rolling (scripted lifts of 30 episodes, seeds 100-129; seeds 0-49 measured once,
README): with VGN's jaw position the soup can's centre sat 4 cm across the palm from the thumb
in the failed top grasps (only three fingertips on it) against 0.5-1 cm in those that lifted,
and VGN's top grasps that lifted were rarer than the superquadrics' tilted ones. Sugar box /
soup can / mustard bottle / pudding box / potted meat can / bleach bottle / drill: ranked as
above 18 / 21 / 15 / 21 / 12 / 11 / 2; centred (at most 3 cm) 14 / 19 / 14 / 28 / 21 / 17 / 8;
centred and rolled 45 degrees 15 / 29 / 14 / 23 / 18 / 17 / 8, 60 degrees (the across-reaching
turn dropped) 18 / 24 / 14 / 28 / 25 / 19 / 8, 75 degrees 19 / 23 / 14 / 28 / 24 / 19 / 8;
rolled 60 degrees and centred by at most 5 cm 17 / 24 / 18 / 29 / 24 / 16 / 8, by at most 10 cm
and not rolled 15 / 19 / 17 / 27 / 19 / 12 / 5. Rolled and not centred: 45 degrees 18 / 15 / 15 /
22 / 18 / 11 / 2; 30 degrees the soup can, potted meat can and mustard bottle 16 / 11 / 15. The
drill still tips out of holds 9-10 cm above its centre of mass: its poses all lie on its top
body.

Views: VGN was trained on volumes of one to a few views 0.48-0.72 m from the scene within 45
degrees of the vertical; the head camera sees the object from about 0.4 m, 45-50 degrees from the
vertical, one side only. That one view was not too thin: from it alone those six proxies got a
reachable grasp in 20 of 20 resets, and the scripted grasp lifted 15 of 60 episodes (seeds 0-9
of each), against 16 of 60 with three more views. `virtual_views` adds such views (free
MuJoCo cameras 0.6 m from the cube's centre on the table, 30 degrees from the vertical, at the
given azimuths; `envs.views`): in this simulation that is a planner choice, views the robot's
head cannot take (a real robot would move its head or fuse frames), so it is off by default.

The observation's `superquadric_center` is, with VGN, the centre of the head camera's segmented
object cloud, as the paper states for its VGN experiments: its per-axis median, as the authors'
public code computes it. Each pose's `axis_point` is set so that its approach line runs through
that centre (the alignment reward is 0 at the planned grasp, as with superquadrics).

Weights: VGN's published `vgn_conv.pth` (ethz-asl/vgn, BSD 3-Clause, copyright ETHZ ASL), a
file the user downloads: `vgn_weights=PATH` or the environment variable ICUB_GRASP_VGN_WEIGHTS.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import torch

from icub_grasp_env.envs.grasp_planners import GRASP_OFFSET, ICUB_RIGHT_HAND
from icub_grasp_env.envs.views import SceneViews
from icub_grasp_env.errors import WeightsFileError
from icub_grasp_env.planning import GraspPose
from icub_grasp_env.planning.grasp import DEFAULT_CONES
from icub_grasp_env.planning.jaw_to_hand import hand_rotations, place_hand, rolled, surface_depth
from icub_grasp_env.planning.tsdf import TSDFVolume
from icub_grasp_env.planning.vgn_detect import QUALITY_THRESHOLD, JawGrasp, detect_grasps
from icub_grasp_env.planning.vgn_net import WEIGHTS_SOURCE, load_vgn

WEIGHTS_ENV = "ICUB_GRASP_VGN_WEIGHTS"
CUBE_SIZE = 0.3  # m, VGN's workspace
TABLE_LEVEL = 0.05  # m: the table's height above the cube's floor in VGN's training scenes
VIEW_DISTANCE = 0.6  # m from the cube's centre on the table (VGN's evaluation views)
VIEW_ELEVATION = -60.0  # deg: 30 degrees from the vertical, looking down
AROUND = (0.0, 90.0, -90.0)
"""Virtual view azimuths (deg, MuJoCo's free camera) clear of the robot: from the far side of the
table (0), the robot's left (90) and its right (-90); the robot's side (180) is the head's."""
VGN_CANDIDATES = 12  # poses offered per plan: 20 of 20 resets per proxy reached one of the first 12
MIN_SEPARATION_DEG = 20.0  # hand orientations closer than this to a better pose are dropped
CLOUD_POINTS = 4000  # object points kept of the fused views, about 3 mm apart
GRID_STEP = 2  # after VGN's local maxima, its grid grasps (`detect_grasps`)
FINGERS_AWAY = -0.6  # max world x component of the fingers' direction (`within_reach`)
HEIGHT_ALLOWANCE = 0.03
"""How high (m) above the cloud's centre a jaw's surface point may lie before `height_excess`
ranks it after the lower ones (as `planning.grasp.HEIGHT_ALLOWANCE` for superquadrics)."""
ACROSS_Y = 0.3  # approach y component beyond which the hand reaches across (`reaches_across`)
TOP_GRASP_DEG = 30.0  # approaches this close to straight down are top grasps (`with_rolls`)
MAX_SHIFT = 0.03  # m: how far `centred` moves a jaw along its plates
ROLL_DEG = 60.0  # how far `with_rolls` turns a top grasp about its closing axis


def weights_path(weights: str | Path | None) -> Path:
    """`weights`, else $ICUB_GRASP_VGN_WEIGHTS; a one-line error when neither is given."""
    chosen = weights if weights is not None else os.environ.get(WEIGHTS_ENV)
    if not chosen:
        raise WeightsFileError(
            f"grasp_planner='vgn' needs VGN's weights: download vgn_conv.pth from "
            f"{WEIGHTS_SOURCE} and pass vgn_weights=PATH or set {WEIGHTS_ENV}"
        )
    return Path(chosen).expanduser()


def height_excess(
    jaws: list[JawGrasp], depths: list[float | None], centre: np.ndarray
) -> np.ndarray:
    """How far (m) each jaw's surface point lies above `centre` beyond HEIGHT_ALLOWANCE (inf
    without a surface): VGN's best grasps of a tall object hold its top, where the hand's
    fingers close on a neck or a cap and the object tips out of them at the lift."""
    excess = np.full(len(jaws), np.inf)
    for n, (jaw, depth) in enumerate(zip(jaws, depths, strict=True)):
        if depth is not None:
            surface = jaw.position + depth * jaw.approach
            excess[n] = max(surface[2] - centre[2] - HEIGHT_ALLOWANCE, 0.0)
    return excess


def reaches_across(jaws: list[JawGrasp]) -> np.ndarray:
    """True for jaws approached along +y beyond ACROSS_Y: the right hand reaching over to the
    object's far (robot's left) side."""
    return np.array([jaw.approach[1] > ACROSS_Y for jaw in jaws], dtype=bool)


def jaw_costs(jaws: list[JawGrasp], depths: list[float | None], centre: np.ndarray) -> np.ndarray:
    """Ranking cost (m) of each jaw, lowest first: `height_excess`, plus 1 m where it
    `reaches_across` (such grasps go last, still offered to the IK)."""
    return height_excess(jaws, depths, centre) + reaches_across(jaws).astype(np.float64)


def centred(jaws: list[JawGrasp], centre: np.ndarray) -> list[JawGrasp]:
    """Each jaw moved along its plates (hand y: approach x closing axis), by at most MAX_SHIFT,
    so that the cloud's centre lies in the plane of its centre line and closing axis: a
    parallel jaw holds anywhere along its plates, the iCub's single thumb only where the object
    lies across it."""
    out: list[JawGrasp] = []
    for jaw in jaws:
        side = np.cross(jaw.approach, jaw.jaw_axis)
        shift = float(np.clip((centre - jaw.position) @ side, -MAX_SHIFT, MAX_SHIFT))
        out.append(JawGrasp(jaw.position + shift * side, jaw.rotation, jaw.width, jaw.quality))
    return out


def with_rolls(jaws: list[JawGrasp]) -> list[JawGrasp]:
    """Each jaw, preceded where it is a top grasp by its `rolled` turns of ROLL_DEG that do not
    reach across, the one nearer the superquadric planner's approach cones first: a hand
    straight over an object pinches its top edges with its fingertips and the bounded fingers
    let it slip; turned, the palm and the curled fingers wrap an edge."""
    cone_axes = np.array([cone.axis for cone in DEFAULT_CONES])
    out: list[JawGrasp] = []
    for jaw in jaws:
        if -jaw.approach[2] >= np.cos(np.deg2rad(TOP_GRASP_DEG)):
            turns = [rolled(jaw, np.deg2rad(sign * ROLL_DEG)) for sign in (1.0, -1.0)]
            turns = [turn for turn in turns if turn.approach[1] <= ACROSS_Y]  # not across
            out += sorted(turns, key=lambda turn: -np.max(cone_axes @ turn.approach))
        out.append(jaw)
    return out


def within_reach(rotations: np.ndarray) -> np.ndarray:
    """False for hand orientations (K, 3, 3) the right arm seldom takes at a pregrasp: fingers
    pointing more than 53 degrees from -x, towards the robot or across it.

    Measured on 10 seeded resets each of the sugar box, soup can, mustard bottle and drill
    proxies (1337 clear poses of VGN's grasps above quality 0.7): the reset's IK reached 322 of
    the 537 poses with the fingers within 53 degrees of -x and 85 of the other 800: skipping
    those spares the reset most of its IK failures (every proxy VGN grasps still got a reachable
    pose in 20 of 20 resets).
    """
    return rotations[:, 0, 0] < FINGERS_AWAY


class VGNPlanner:
    """Plans from depth views (`plan_views`); see the module docstring for the pipeline.

    `weights`: VGN's `vgn_conv.pth` (None: $ICUB_GRASP_VGN_WEIGHTS); `virtual_views`: azimuths
    of extra views fused with the head camera's (for instance `AROUND`); `threshold`: VGN's
    quality threshold; `max_candidates`: poses offered to the reset's IK.
    """

    demo_close_lead = 10.0
    """The scripted grasp's squeeze from these poses (`DemonstrationPolicy.close_lead`; the
    superquadrics' 3): they hold the objects higher above their centres of mass, and at 3 the
    drill tipped out. Lifts of 30 episodes, seeds 130-159, drill / bleach bottle / mustard
    bottle: lead 3: 7 / 12 / 17; lead 10: 13 / 16 / 28 (stopping the approach at the pose
    instead of 2 cm past: 12 / 11 / 27; lead 6 so: 12 / 10 / 26). Seeds 100-129, the drill at
    leads 1.5, 3, 6: 6, 8, 9. Chosen there; seeds 0-49 measured once (README)."""

    def __init__(
        self,
        weights: str | Path | None = None,
        virtual_views: tuple[float, ...] = (),
        threshold: float = QUALITY_THRESHOLD,
        max_candidates: int = VGN_CANDIDATES,
    ):
        self.net = load_vgn(weights_path(weights))
        self.virtual_views, self.threshold = tuple(virtual_views), float(threshold)
        self.max_candidates = max_candidates
        self.offset = np.asarray(GRASP_OFFSET, dtype=np.float64)

    def plan_views(
        self, views: SceneViews, points: np.ndarray, table_height: float, rng: np.random.Generator
    ) -> tuple[list[GraspPose], np.ndarray] | None:
        """Hand poses, best first, and the centre of `points` (the head camera's object cloud)."""
        del rng  # VGN is deterministic
        centre = np.median(points, axis=0)
        middle = 0.5 * (points.min(axis=0) + points.max(axis=0))
        half = 0.5 * CUBE_SIZE
        origin = np.array([middle[0] - half, middle[1] - half, table_height - TABLE_LEVEL])
        volume = TSDFVolume(origin, CUBE_SIZE)
        target = np.array([middle[0], middle[1], table_height])
        fused = [views.head()] + [
            views.virtual(target, VIEW_DISTANCE, azimuth, VIEW_ELEVATION)
            for azimuth in self.virtual_views
        ]
        for view in fused:
            volume.integrate(view)
        grid = volume.grid()
        with torch.inference_mode():
            quality, rotation, width = self.net.fast_forward(torch.from_numpy(grid)[None, None])
        jaws = detect_grasps(
            grid,
            quality[0, 0].numpy(),
            rotation[0].numpy(),
            width[0, 0].numpy(),
            origin,
            volume.voxel_size,
            self.threshold,
            GRID_STEP,
        )
        jaws = centred(with_rolls(jaws), centre)
        cloud = np.vstack([points] + [view.object_points() for view in fused[1:]])
        cloud = cloud[:: max(1, len(cloud) // CLOUD_POINTS)]  # enough to find surfaces
        poses = self._hand_poses(jaws, cloud, volume, table_height, centre)
        return ([_through(pose, centre) for pose in poses], centre) if poses else None

    def _hand_poses(
        self,
        jaws: list[JawGrasp],
        cloud: np.ndarray,
        volume: TSDFVolume,
        table_height: float,
        centre: np.ndarray,
    ) -> list[GraspPose]:
        """Up to `max_candidates` clear hand poses within reach, the jaws ranked by
        `jaw_costs` (VGN's order among equals), each at least MIN_SEPARATION_DEG from the
        orientations kept from earlier jaws (a jaw's own two are 180 degrees apart)."""
        depths = [surface_depth(jaw, cloud) for jaw in jaws]
        order = np.argsort(jaw_costs(jaws, depths, centre), kind="stable")
        kept: list[GraspPose] = []
        taken = np.empty((0, 3, 3))
        cos_min = np.cos(np.deg2rad(MIN_SEPARATION_DEG))
        all_rotations = hand_rotations(jaws)
        reachable = within_reach(all_rotations.reshape(-1, 3, 3)).reshape(all_rotations.shape[:2])
        for n in order:
            jaw, depth, rotations = jaws[n], depths[n], all_rotations[n][reachable[n]]
            cos = 0.5 * (np.einsum("kij,rij->rk", taken, rotations) - 1.0)  # of the angles
            rotations = rotations[~np.any(cos > cos_min, axis=1)]
            for rotation in rotations if depth is not None else ():
                pose = place_hand(
                    jaw,
                    rotation,
                    depth,
                    volume.is_free,
                    table_height,
                    ICUB_RIGHT_HAND["hand_points"],
                    self.offset,
                    ICUB_RIGHT_HAND["standoffs"],
                )
                if pose is None:
                    continue
                kept.append(pose)
                taken = np.concatenate([taken, rotation[None]])
                if len(kept) == self.max_candidates:
                    return kept
        return kept


def _through(pose: GraspPose, centre: np.ndarray) -> GraspPose:
    """`pose` with its axis point where its approach line meets the centre's hand-frame xy."""
    local = pose.rotation.T @ (centre - pose.position)
    axis_point = np.array([local[0], local[1], 0.0])
    return GraspPose(pose.position, pose.rotation, pose.score, pose.approach_axis, axis_point)
