"""The training CLI's grasp planner settings: `--set grasp_planner=vgn` and `vgn_weights` reach
the env; a bad value or a missing weights file stops the run with one line, before any folder."""

from __future__ import annotations

import pytest
from agent_envs import TINY
from resprect_agent.config import load_config
from resprect_agent.env_factory import EnvSpec, make_env
from resprect_agent.errors import ConfigError


def test_the_planner_settings_parse_and_default_to_superquadrics():
    assert load_config("cpu").grasp_planner == "superquadrics"
    config = load_config("cpu", None, ["grasp_planner=vgn", "vgn_weights=/data/vgn_conv.pth"])
    assert (config.grasp_planner, config.vgn_weights) == ("vgn", "/data/vgn_conv.pth")
    with pytest.raises(ConfigError, match="'grasp_planner' in --set: 'gpd' is not allowed"):
        load_config("cpu", None, ["grasp_planner=gpd"])


def test_a_missing_weights_file_exits_2_with_one_line_and_no_folder(tmp_path, capsys):
    from resprect_agent.train import main

    out = tmp_path / "run"
    missing = tmp_path / "vgn_conv.pth"
    args = ["--method", "sac", "--obj", "tomato_soup_can", "--out", str(out), *TINY]
    code = main([*args, "--set", "grasp_planner=vgn", "--set", f"vgn_weights={missing}"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1, err
    assert f"VGN weights {missing} not found" in err and "ethz-asl/vgn" in err
    assert not out.exists()


def test_the_env_spec_makes_the_env_with_vgn(vgn_weights):
    from icub_grasp_env.envs.vgn_planner import VGNPlanner

    env = make_env(
        EnvSpec(obj="tomato_soup_can", grasp_planner="vgn", vgn_weights=str(vgn_weights))
    )
    assert isinstance(env.unwrapped.planner, VGNPlanner)
    obs, _ = env.reset(seed=0)
    assert obs["superquadric_center"].shape == (3,)
    env.close()
