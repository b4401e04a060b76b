"""Every method end to end on ICubGrasp-v0 for a few hundred steps (skips until the env exists)."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import gymnasium as gym
import pytest
from agent_envs import TINY
from resprect_agent.env_factory import register_icub
from resprect_agent.methods import METHODS
from resprect_agent.train import main
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

register_icub()
pytestmark = pytest.mark.skipif(
    "ICubGrasp-v0" not in gym.registry, reason="ICubGrasp-v0 is not registered (icub_grasp_env)"
)

OBJ = "mustard_bottle"
EPISODE = [
    "--max-episode-steps",
    "40",
    "--set",
    "gpayn_demo_transitions=60",
    "--set",
    "eval_seed=0",
]


def icub_run(out: Path, method: str, *extra: str, steps: int = 200) -> int:
    args = ["--method", method, "--obj", OBJ, "--out", str(out), "--total-timesteps", str(steps)]
    return main([*args, *EPISODE, *TINY, "--set", f"eval_every={steps}", *extra])


@pytest.fixture(scope="module")
def icub_base(tmp_path_factory) -> Path:
    """A G-PAYN base policy (the paper's base), trained for a few steps."""
    out = tmp_path_factory.mktemp("icub_base")
    assert icub_run(out, "gpayn", steps=100) == 0
    return out / "checkpoints" / "last.pt"


REPTILE = [
    "--set", f"reptile_objects={OBJ},proc_000", "--set", "reptile_inner_steps=40",
    "--set", "reptile_meta_iterations=2",
]  # fmt: skip
PPO = [  # rollouts of 2 envs x 50 steps: 200 steps are two of them
    "--set", "ppo_num_envs=2", "--set", "ppo_steps_per_env=50", "--set", "ppo_vectorization=sync",
]  # fmt: skip


@pytest.mark.parametrize("method", list(METHODS))
def test_method_runs_and_writes_its_outputs(tmp_path, method, icub_base) -> None:
    extra = ["--base", str(icub_base)] if METHODS[method].needs_base else []
    extra += REPTILE if method == "reptile" else []
    extra += PPO if method == "ppo" else []
    assert icub_run(tmp_path, method, *extra) == 0
    with (tmp_path / "metrics.csv").open() as f:
        table = list(csv.DictReader(f))
    trains = METHODS[method].trains
    assert float(table[-1]["timesteps"]) == (200 if trains else 0)
    assert 0.0 <= float(table[-1]["success_rate"]) <= 1.0
    tb = EventAccumulator(str(tmp_path / "tensorboard"))
    tb.Reload()
    assert "eval/success_rate" in tb.Tags()["scalars"]
    if trains:
        assert any(tag.startswith("losses/") for tag in tb.Tags()["scalars"])
        assert (tmp_path / "checkpoints" / "last.pt").is_file()
    assert (tmp_path / "success_rate.png").read_bytes()[:4] == b"\x89PNG"


def test_unknown_object_is_a_one_line_error(tmp_path, capsys) -> None:
    code = main(["--method", "sac", "--obj", "no_such_thing", "--out", str(tmp_path), *TINY])
    err = capsys.readouterr().err
    assert code == 2 and "no_such_thing" in err and err.count("\n") == 1, err


def test_a_comma_list_of_objects_is_the_env_list() -> None:
    from resprect_agent.env_factory import EnvSpec, make_env

    env = make_env(EnvSpec(obj="sugar_box,power_drill"))
    assert env.unwrapped.object_names == ["sugar_box", "power_drill"]
    env.close()


@pytest.mark.parametrize(
    ("option", "env_key", "obs_key", "size"),
    [("object_pose_obs", "privileged", "object_pose", 7), ("elapsed_obs", "elapsed", "elapsed", 1)],
)
def test_an_observation_option_adds_its_key_and_a_base_must_match(
    tmp_path, icub_base, capsys, option, env_key, obs_key, size
):
    from resprect_agent.core.checkpoint import Checkpoint

    run = tmp_path / "with"
    assert icub_run(run, "sac", "--set", f"{option}=true", steps=50) == 0
    config = json.loads((run / "config.json").read_text())
    assert config[option] and config["env"][env_key]
    assert Checkpoint.load(run / "checkpoints" / "last.pt").spaces.obs[obs_key] == [size]
    capsys.readouterr()
    without_base = ["--base", str(icub_base), "--set", f"{option}=true"]
    assert icub_run(tmp_path / "resprect", "resprect", *without_base, steps=50) == 2
    err = capsys.readouterr().err
    assert f"add --set {option}=False as it was" in err and err.count("\n") == 1, err
    assert not (tmp_path / "resprect").exists()


def test_ppo_refuses_object_pose_obs(tmp_path, capsys) -> None:
    code = icub_run(tmp_path / "ppo", "ppo", *PPO, "--set", "object_pose_obs=true", steps=100)
    err = capsys.readouterr().err
    assert code == 2 and "ppo_privileged_critic" in err and err.count("\n") == 1, err
    assert not (tmp_path / "ppo").exists()
