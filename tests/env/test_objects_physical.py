"""Physical checks of every kind of object: compiles when attached, volume, mass, size, rest."""

from __future__ import annotations

import os
from pathlib import Path

import mujoco
import numpy as np
import pytest
import trimesh
from asset_convert.cli import main as asset_convert
from asset_convert.objects.ycb_table import YCB_VIDEO
from filelock import FileLock
from icub_grasp_env.objects import ObjectAsset, resolve
from icub_grasp_env.objects.procedural import procedural_mesh, procedural_names, procedural_shape
from icub_grasp_env.objects.proxies import PROXY_NAMES, proxy_mesh, proxy_row

TABLE_TOP = 0.95  # m, as in the env (docs/task.md section 2)
TIMESTEP = 0.005
SETTLE_S, HOLD_S = 1.0, 2.0
PROCEDURAL_SAMPLE = sorted(np.random.default_rng(0).choice(procedural_names(), 10, replace=False))


def table_scene(asset: ObjectAsset) -> mujoco.MjModel:
    """A minimal scene: a table box and the object's body attached on a free joint."""
    scene = mujoco.MjSpec()
    scene.option.timestep = TIMESTEP
    scene.worldbody.add_geom(
        name="table",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[0.4, 0.4, 0.025],
        pos=[0, 0, TABLE_TOP - 0.025],
    )
    child = mujoco.MjSpec.from_file(str(asset.mjcf_path))
    body = scene.worldbody.add_frame().attach_body(child.body("object"), "obj-", "")
    body.add_freejoint()
    return scene.compile()


def rotation_deg(q0: np.ndarray, q1: np.ndarray) -> float:
    """Angle of the rotation between two unit quaternions, in degrees."""
    return float(np.rad2deg(2 * np.arccos(min(1.0, abs(float(np.dot(q0, q1)))))))


def collision_volume(asset: ObjectAsset) -> float:
    """Sum of the volumes of the object's collision meshes, read back from its files."""
    spec = mujoco.MjSpec.from_file(str(asset.mjcf_path))
    files = [m.file for m in spec.meshes if "_collision_" in m.name]
    assert files, "the object has no collision meshes"
    return sum(trimesh.load(asset.mjcf_path.parent / f, force="mesh").volume for f in files)


def check_object(asset: ObjectAsset, volume: float, mass: float, size: np.ndarray) -> None:
    """The issue's checks: compiles, volume ratio, mass and size within 10 %, rests still."""
    ratio = collision_volume(asset) / volume
    assert 0.9 <= ratio <= 1.4, f"{asset.name}: collision / object volume {ratio:.3f}"
    assert asset.resting_poses and len(asset.resting_heights) == len(asset.resting_poses)
    model = table_scene(asset)
    body = model.body("obj-object").id
    assert model.njnt == 1 and model.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE
    assert model.body_mass[body] == pytest.approx(mass, rel=0.10)
    geoms = [g for g in range(model.ngeom) if model.geom_bodyid[g] == body]
    colliding = [g for g in geoms if model.geom_contype[g]]
    assert all(model.geom_condim[g] == 6 and model.geom_friction[g][0] == 0.5 for g in colliding)
    assert any(model.geom_contype[g] == model.geom_conaffinity[g] == 0 for g in geoms)
    for quat, height in zip(asset.resting_poses, asset.resting_heights, strict=True):
        data = mujoco.MjData(model)
        data.qpos[:7] = [0, 0, TABLE_TOP + height + 0.002, *quat]
        mujoco.mj_step(model, data, round(SETTLE_S / TIMESTEP))
        pos0, quat0 = data.xpos[body].copy(), data.xquat[body].copy()
        assert pos0[2] - TABLE_TOP == pytest.approx(height, abs=0.005), "not resting where recorded"
        mujoco.mj_step(model, data, round(HOLD_S / TIMESTEP))
        moved = np.linalg.norm(data.xpos[body] - pos0)
        assert moved < 0.005, f"{asset.name}: moved {moved * 1000:.1f} mm after settling"
        assert rotation_deg(quat0, data.xquat[body]) < 3.0, f"{asset.name}: turned after settling"
    assert asset.size == pytest.approx(size, rel=0.10), f"{asset.name}: size {asset.size}"


@pytest.fixture(autouse=True)
def _tmp_cache(tmp_path_factory: pytest.TempPathFactory, monkeypatch: pytest.MonkeyPatch) -> None:
    """Built-in objects go to one temporary cache for this module; no user library."""
    monkeypatch.setenv("ICUB_GRASP_CACHE", str(tmp_path_factory.getbasetemp() / "cache"))
    monkeypatch.setenv("ICUB_GRASP_ASSETS", str(tmp_path_factory.getbasetemp() / "no_library"))


@pytest.fixture(scope="session")
def scan_library(ycb_dir: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The seven real scans converted once (two processes) into a temporary library.

    Under xdist the workers share one library in the run's common temp folder: the first converts
    under a lock, the others find every object current (the re-conversion no-op).
    """
    shared = os.environ.get("PYTEST_XDIST_WORKER") is not None
    root = tmp_path_factory.getbasetemp().parent if shared else tmp_path_factory.getbasetemp()
    library = root / "ycb_scans"
    with FileLock(str(root / "ycb_scans.lock")):
        assert asset_convert(["ycb", str(ycb_dir), "--out", str(library), "--jobs", "2"]) == 0
    return library


@pytest.mark.slow
@pytest.mark.parametrize("row", YCB_VIDEO, ids=lambda row: row.object_id)
def test_scan_passes_physical_checks(
    row, scan_library: Path, ycb_dir: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Each converted YCB scan: volume, table mass and size, resting still on a table; textured."""
    monkeypatch.setenv("ICUB_GRASP_ASSETS", str(scan_library))
    asset = resolve(row.object_id)
    assert asset.source == "scan" and asset.mjcf_path.is_relative_to(scan_library)
    assert (asset.mjcf_path.parent / "texture.png").is_file()
    source = trimesh.load(ycb_dir / row.object_id / "google_16k" / "textured.obj", force="mesh")
    source.merge_vertices()
    volume = source.volume if source.is_watertight else voxel_volume(source)
    check_object(asset, volume, row.mass, np.array(row.dimensions))


def voxel_volume(mesh: trimesh.Trimesh) -> float:
    """Filled-voxel volume of a mesh that is not watertight (1/96 of its longest side)."""
    return float(mesh.voxelized(mesh.extents.max() / 96).fill().volume)


@pytest.mark.parametrize("name", PROXY_NAMES)
def test_proxy_passes_physical_checks(name: str) -> None:
    """Each built-in proxy has its table mass and size and rests still."""
    asset = resolve(name)
    assert asset.source == "proxy"
    row = proxy_row(name)
    check_object(asset, proxy_mesh(name).volume, row.mass, np.array(row.dimensions))


@pytest.mark.parametrize("name", PROCEDURAL_SAMPLE)
def test_procedural_passes_physical_checks(name: str) -> None:
    """A seeded sample of the procedural set passes the same checks (sizes as generated)."""
    asset = resolve(name)
    assert asset.source == "procedural"
    shape = procedural_shape(name)
    mesh = procedural_mesh(shape)
    # the pipeline may swap the two footprint axes; height stays z
    expected = np.array([*sorted(mesh.extents[:2], reverse=True), mesh.extents[2]])
    check_object(asset, mesh.volume, shape.mass, expected)


STANDING = {"pudding_box": (0.090, 0.45), "power_drill": (0.187, 0.53)}
"""Height (m) of the two flat paper objects in their graspable configuration, the first resting
pose (the pudding box on a long narrow face, the drill on its battery base: docs/task.md), and
the least height of the centre of mass as a share of it (the drill's battery end down, its centre
of mass is nearer the barrel: 0.57; on its barrel 0.43)."""


def _height_range(model: mujoco.MjModel, data: mujoco.MjData) -> tuple[float, float]:
    """Lowest and highest z of the object's collision mesh vertices."""
    z = []
    for g in np.flatnonzero((model.geom_contype != 0) & (model.geom_bodyid != 0)):
        mesh = model.geom_dataid[g]
        start = model.mesh_vertadr[mesh]
        vertices = model.mesh_vert[start : start + model.mesh_vertnum[mesh]]
        z.append(data.geom_xpos[g][2] + vertices @ data.geom_xmat[g].reshape(3, 3)[2])
    z = np.concatenate(z)
    return float(z.min()), float(z.max())


def check_standing(asset: ObjectAsset, height: float, centre_share: float) -> None:
    """Put down in its first resting pose with nothing else touching it, the object stands
    `height` tall, its centre of mass where recorded and at least `centre_share` of the height
    up, and stays put over 2 s."""
    model = table_scene(asset)
    body = model.body("obj-object").id
    data = mujoco.MjData(model)
    data.qpos[:7] = [0, 0, TABLE_TOP + asset.resting_heights[0] + 0.002, *asset.resting_poses[0]]
    mujoco.mj_step(model, data, round(SETTLE_S / TIMESTEP))
    low, high = _height_range(model, data)
    assert low == pytest.approx(TABLE_TOP, abs=0.001)
    assert high - low == pytest.approx(height, rel=0.05), f"{asset.name} stands {high - low:.3f} m"
    centre = data.xpos[body][2] - TABLE_TOP
    assert centre == pytest.approx(asset.resting_heights[0], abs=0.002)
    assert centre > centre_share * height, f"{asset.name} stands on the wrong end"
    pos0, quat0 = data.xpos[body].copy(), data.xquat[body].copy()
    mujoco.mj_step(model, data, round(HOLD_S / TIMESTEP))
    assert np.linalg.norm(data.xpos[body] - pos0) < 0.001
    assert rotation_deg(quat0, data.xquat[body]) < 1.0


@pytest.mark.parametrize("name", sorted(STANDING))
def test_flat_proxy_first_stands_in_its_graspable_configuration(name: str) -> None:
    check_standing(resolve(name), *STANDING[name])


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(STANDING))
def test_flat_scan_first_stands_in_its_graspable_configuration(
    name: str, scan_library: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("ICUB_GRASP_ASSETS", str(scan_library))
    asset = resolve(name)
    assert asset.source == "scan"
    check_standing(asset, *STANDING[name])


def test_power_drill_proxy_is_decomposed() -> None:
    """The drill proxy is non-convex, so CoACD splits it into several convex parts."""
    asset = resolve("power_drill")
    spec = mujoco.MjSpec.from_file(str(asset.mjcf_path))
    assert sum("_collision_" in m.name for m in spec.meshes) >= 2
