"""Bad keyword arguments of ICubGrasp-v0 fail at construction with an error naming the fix."""

from __future__ import annotations

import pytest
from icub_grasp_env.envs import ICubGraspEnv
from icub_grasp_env.errors import InvalidArgumentError, UnknownObjectError


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"obs_mode": "rgb"}, "obs_mode='rgb' is not allowed: use one of ['state', 'pixels']"),
        ({"render_mode": "video"}, "render_mode='video' is not allowed"),
        (
            {"grasp_planner": "gpd"},
            "grasp_planner='gpd' is unknown: use one of ['superquadrics', 'vgn']",
        ),
        ({"grasp_planner": 3}, "an object with plan(points, table_height, rng)"),
        ({"privileged": "yes"}, "privileged='yes' must be True or False"),
        ({"hand_frame": 1}, "hand_frame=1 must be True or False"),
        ({"elapsed": "yes"}, "elapsed='yes' must be True or False"),
        ({"ik_failure": "ignore"}, "ik_failure='ignore' is not allowed"),
        ({"max_episode_steps": 0}, "max_episode_steps=0 must be a positive integer"),
        ({"max_reset_attempts": 2.5}, "max_reset_attempts=2.5 must be a positive integer"),
        ({"image_size": (224,)}, "image_size=(224,) must be (height, width)"),
        ({"image_size": (0, 64)}, "integers in 1..1024"),
        ({"object_x_range": (-0.2, -0.3)}, "object_x_range=(-0.2, -0.3) must be (low, high)"),
        ({"object_y_range": (0.0, 1.5)}, "object_y_range=(0.0, 1.5) must be (low, high)"),
        ({"obj": []}, "obj=[] is not an object"),
        ({"obj": 7}, "one of the sets ['library', 'procedural', 'ycb_video']"),
    ],
)
def test_invalid_argument(kwargs, message):
    with pytest.raises(InvalidArgumentError) as error:
        ICubGraspEnv(**kwargs)
    assert message in str(error.value)


def test_human_mode_without_display(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with pytest.raises(InvalidArgumentError, match="needs a display"):
        ICubGraspEnv(render_mode="human")


def test_unknown_object_names_close_matches():
    with pytest.raises(UnknownObjectError, match="mustard"):
        ICubGraspEnv(obj="mustard_botle")
