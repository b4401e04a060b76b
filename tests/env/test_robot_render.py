"""Offscreen rendering of the head camera and the `python -m icub_grasp_env.view` command."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from icub_grasp_env import view


@pytest.fixture(scope="module")
def gl_renderer_ok() -> None:
    try:
        with mujoco.Renderer(mujoco.MjModel.from_xml_string("<mujoco/>"), 8, 8):
            pass
    except Exception as exc:  # no GL backend on this machine
        pytest.skip(f"no offscreen GL backend ({type(exc).__name__}: {exc})")


def test_head_camera_image_is_not_blank(gl_renderer_ok):
    image = view.render_initial_posture("head_camera", 160, 120)
    assert image.shape == (120, 160, 3)
    assert image.std() > 5.0 and len(np.unique(image.reshape(-1, 3), axis=0)) > 50


def test_view_command_writes_a_png(gl_renderer_ok, tmp_path, capsys):
    out = tmp_path / "robot.png"
    assert view.main(["--out", str(out), "--width", "96", "--height", "64"]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "wrote" in capsys.readouterr().out


def test_view_rejects_oversized_images(capsys):
    assert view.main(["--width", "4000"]) == 2
    assert "within 640x480" in capsys.readouterr().err
