"""ICubGrasp-v0 in gymnasium's vector envs, and the head camera across a fork."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import gymnasium as gym
import icub_grasp_env  # noqa: F401  (registers ICubGrasp-v0)
import numpy as np
import pytest
from icub_grasp_env.errors import ModelBuildError

OBJ = "tomato_soup_can"

ASYNC_RUN = f"""
import json, gymnasium as gym, icub_grasp_env
envs = gym.make_vec("ICubGrasp-v0", num_envs=2, vectorization_mode="async", obj="{OBJ}",
                    privileged=True)
first, _ = envs.reset(seed=3)
for _ in range(5):
    obs, reward, terminated, truncated, info = envs.step(envs.action_space.sample())
shapes = {{k: list(v.shape) for k, v in obs.items()}}
reset = {{k: v.tolist() for k, v in first.items()}}
print(json.dumps({{"reset": reset, "step": shapes, "reward": reward.tolist()}}))
envs.close()
"""


def test_async_vector_env_with_forked_workers_runs_each_seed() -> None:
    """The default (fork) AsyncVectorEnv: the parent's env, made to read the spaces, renders
    nothing, so the workers' cameras start cleanly; worker i is the env seeded 3 + i."""
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    run = subprocess.run(
        [sys.executable, "-c", ASYNC_RUN], capture_output=True, text=True, timeout=240, env=env
    )
    assert run.returncode == 0, run.stderr[-2000:]
    out = json.loads(run.stdout.splitlines()[-1])
    assert out["step"]["cartesian"] == [2, 6] and out["step"]["joints"] == [2, 9]
    assert len(out["reward"]) == 2
    single = gym.make("ICubGrasp-v0", obj=OBJ, privileged=True)
    for i in range(2):
        alone, _ = single.reset(seed=3 + i)
        for key, value in alone.items():
            np.testing.assert_allclose(out["reset"][key][i], value, rtol=0, atol=1e-9)
    assert out["reset"]["object_pose"][0] != out["reset"]["object_pose"][1]
    single.close()


@pytest.mark.skipif(os.environ.get("MUJOCO_GL") != "egl", reason="the fork guard is for EGL")
def test_a_fork_after_rendering_with_egl_is_an_error_not_a_hang() -> None:
    parent = gym.make("ICubGrasp-v0", obj=OBJ)
    parent.reset(seed=0)  # this process now holds an EGL context
    envs = gym.make_vec("ICubGrasp-v0", num_envs=1, vectorization_mode="async", obj=OBJ)
    envs.reset_async(seed=0)
    with pytest.raises(ModelBuildError, match="forked from one that had rendered with EGL"):
        envs.reset_wait(timeout=120)
    envs.close()
    parent.close()
