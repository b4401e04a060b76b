"""Our agents on other Gymnasium envs: gymnasium-robotics' Adroit door (the ``robotics`` extra)."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest
from agent_envs import TINY
from resprect_agent.core.checkpoint import load_checkpoint
from resprect_agent.core.flatten import ObsFlattener
from resprect_agent.core.metrics import COLUMNS, END_COLUMNS
from resprect_agent.env_factory import EnvSpec, make_env
from resprect_agent.errors import EnvSetupError
from resprect_agent.train import main

pytest.importorskip(
    "gymnasium_robotics",
    reason="gymnasium-robotics is not installed (pip install -e '.[robotics]')",
)


def test_sac_trains_on_adroit_door(tmp_path) -> None:
    """300 SAC steps on AdroitHandDoor-v1 write the run folder; its 200-step limit ends the
    evaluation episode and its ``info["success"]`` is the success rate's source."""
    out = tmp_path / "door"
    args = ["--method", "sac", "--env", "AdroitHandDoor-v1", "--out", str(out)]
    assert main([*args, "--total-timesteps", "300", *TINY, "--set", "eval_every=300"]) == 0
    with (out / "metrics.csv").open() as f:
        table = list(csv.DictReader(f))
    assert list(table[0]) == [*COLUMNS, *END_COLUMNS]
    assert [r["timesteps"] for r in table] == ["0", "300"]  # the start, the end
    row = {k: float(v) for k, v in table[-1].items()}
    assert row["timesteps"] == 300 and row["episode_length"] == 200
    assert row["end_time_limit"] == 1.0 and row["success_rate"] in (0.0, 1.0)
    assert np.isfinite(row["mean_return"])
    assert json.loads((out / "config.json").read_text())["env"]["id"] == "AdroitHandDoor-v1"
    checkpoint = load_checkpoint(out)
    assert checkpoint.spaces.obs == {"": [39]} and len(checkpoint.spaces.action_low) == 28
    assert (out / "success_rate.png").is_file() and (out / "tensorboard").is_dir()


def test_adroit_success_is_read_as_is_success() -> None:
    """The door's ``info["success"]`` is copied to ``is_success``, the key the agents read."""
    env = make_env(EnvSpec(id="AdroitHandDoor-v1"))
    env.reset(seed=0)
    _, _, _, _, info = env.step(env.action_space.sample())
    assert info["is_success"] is bool(info["success"]) and info["is_success"] is False


def test_goal_task_is_flattened_or_its_failure_named() -> None:
    """HandManipulateBlock-v1's goal observation (a Dict) flattens where the task works; on the
    project's mujoco 4.1 it fails inside gymnasium-robotics (README), and the error is one line
    naming the env and the failed assertion's place, not a bare AssertionError."""
    try:
        env = make_env(EnvSpec(id="HandManipulateBlock-v1"))
    except EnvSetupError as err:
        assert "HandManipulateBlock-v1" in str(err) and "assertion failed in" in str(err)
        return
    flatten = ObsFlattener(env.observation_space)
    obs, _ = env.reset(seed=0)
    assert set(flatten.shapes) == {"achieved_goal", "desired_goal", "observation"}
    assert flatten(obs).shape == (flatten.dim,)
