"""Over seeded resets, the superquadric fit on the head camera's cloud puts the object centre
within 1 cm of the true centre (the centre of the proxy's collision geometry: its bounding box in
the object frame, placed by the free joint), and another sample of the same cloud moves it by
under 3 mm (the former fit on the paper's ~100 points moved it by more on 4-5 of these 20 resets
of three of the four proxies, by up to 13 mm).

Checked on the four proxies a superquadric represents. Not on the mustard bottle, the bleach
cleanser or the power drill: the fit cost's best superquadric is off their box centre even on
their full surface (19-23, 27-28 and 7-25 mm), and on the head camera's view it is 20, 28 and 13 mm
(median, seeds 1000-1039; 0, 0 and 30 % of resets within 1 cm).
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from icub_grasp_env.envs import ICubGraspEnv, grasp_planners
from icub_grasp_env.planning import fit_superquadric

SEEDS = range(20)
TOLERANCE = 0.01  # m, fitted centre to the true one
SAMPLE_TOLERANCE = 0.003  # m, fitted centre to that of another sample of the same cloud
MIN_WITHIN = 19  # of the 20 resets


def _local_box_centre(model: mujoco.MjModel, body: int) -> np.ndarray:
    """Centre of the bounding box, in the body frame, of the body's collision geometry."""
    corners = []
    for geom in np.flatnonzero(model.geom_bodyid == body):
        rotation = np.zeros(9)
        mujoco.mju_quat2Mat(rotation, model.geom_quat[geom])
        if model.geom_type[geom] == mujoco.mjtGeom.mjGEOM_MESH:
            mesh = model.geom_dataid[geom]
            start = model.mesh_vertadr[mesh]
            vertices = model.mesh_vert[start : start + model.mesh_vertnum[mesh]]
        else:  # the geom's own box: centre and half sizes in the geom frame
            centre, half = model.geom_aabb[geom][:3], model.geom_aabb[geom][3:]
            signs = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).reshape(3, -1).T
            vertices = centre + signs * half
        corners.append(vertices @ rotation.reshape(3, 3).T + model.geom_pos[geom])
    corners = np.concatenate(corners)
    return 0.5 * (corners.min(axis=0) + corners.max(axis=0))


@pytest.mark.slow
@pytest.mark.parametrize("obj", ["sugar_box", "tomato_soup_can", "pudding_box", "potted_meat_can"])
def test_fitted_centre_within_1cm_and_stable_over_the_sample(obj, monkeypatch, tmp_path) -> None:
    monkeypatch.setenv("ICUB_GRASP_ASSETS", str(tmp_path))  # the built-in proxy, not a scan
    clouds: list[np.ndarray] = []

    def recording_fit(points, **kwargs):
        clouds.append(points)
        return fit_superquadric(points, **kwargs)

    monkeypatch.setattr(grasp_planners, "fit_superquadric", recording_fit)
    env = ICubGraspEnv(obj=obj)
    model, data = env.scene.model, env.data
    body = env.scene.ids.object_body
    local = _local_box_centre(model, body)
    errors, sample_shifts = [], []
    for seed in SEEDS:
        env.reset(seed=seed)
        centre = env.episode_start.center  # of the last fit: the placement the episode keeps
        truth = data.xpos[body] + data.xmat[body].reshape(3, 3) @ local
        errors.append(np.linalg.norm(centre - truth))
        other = fit_superquadric(clouds[-1], rng=np.random.default_rng(seed + 500))
        sample_shifts.append(np.linalg.norm(other.center - centre))
    env.close()
    errors, sample_shifts = 1000 * np.array(errors), 1000 * np.array(sample_shifts)
    print(
        f"{obj}: centre error median {np.median(errors):.1f} mm, max {errors.max():.1f} mm; "
        f"another sample moves it by {np.median(sample_shifts):.1f} mm median, "
        f"{sample_shifts.max():.1f} max"
    )
    assert np.sum(errors <= 1000 * TOLERANCE) >= MIN_WITHIN, np.round(errors, 1)
    assert np.sum(sample_shifts <= 1000 * SAMPLE_TOLERANCE) >= MIN_WITHIN, np.round(
        sample_shifts, 1
    )
