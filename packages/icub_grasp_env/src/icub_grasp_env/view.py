"""Render the iCub at the table to a PNG, or open the MuJoCo viewer (`--interactive`)."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

import numpy as np

CAMERAS = ("overview", "head_camera")


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    """Command-line options of the viewer."""
    parser = argparse.ArgumentParser(prog="python -m icub_grasp_env.view", description=__doc__)
    parser.add_argument("--out", type=Path, default=Path("robot.png"), help="PNG file to write")
    parser.add_argument("--camera", choices=CAMERAS, default="overview", help="camera to render")
    parser.add_argument("--width", type=int, default=640, help="image width (pixels, <= 640)")
    parser.add_argument("--height", type=int, default=480, help="image height (pixels, <= 480)")
    parser.add_argument("--interactive", action="store_true", help="open mujoco.viewer (display)")
    return parser.parse_args(argv)


def render_initial_posture(camera: str, width: int, height: int) -> np.ndarray:
    """RGB image (height, width, 3) of the scene in the initial posture seen from `camera`."""
    import mujoco

    from icub_grasp_env.robot import scene_spec, set_initial_posture

    model = scene_spec().compile()
    data = mujoco.MjData(model)
    set_initial_posture(model, data)
    with mujoco.Renderer(model, height=height, width=width) as renderer:
        renderer.update_scene(data, camera=camera)
        return renderer.render()


def _write_png(image: np.ndarray, path: Path) -> None:
    """Write `image` to `path` through a temporary file in the same folder (atomic)."""
    from PIL import Image

    from icub_grasp_env.converter import atomic_file

    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_file(path) as stream:
        Image.fromarray(image).save(stream, format="PNG")


def _open_viewer() -> None:
    """The interactive MuJoCo viewer on the scene in the initial posture (needs a display)."""
    import mujoco
    import mujoco.viewer

    from icub_grasp_env.robot import scene_spec, set_initial_posture

    model = scene_spec().compile()
    data = mujoco.MjData(model)
    set_initial_posture(model, data)
    mujoco.viewer.launch(model, data)


def main(argv: list[str] | None = None) -> int:
    """Entry point: writes the PNG (or opens the viewer); returns the exit status."""
    args = parse_args(argv)
    if args.interactive:
        if not os.environ.get("DISPLAY") and sys.platform.startswith("linux"):
            print(
                "error: --interactive needs a display (DISPLAY is not set); drop --interactive "
                "to render a PNG",
                file=sys.stderr,
            )
            return 2
        _open_viewer()
        return 0
    if not (0 < args.width <= 640 and 0 < args.height <= 480):
        print(
            f"error: --width/--height must be within 640x480, got {args.width}x{args.height}",
            file=sys.stderr,
        )
        return 2
    os.environ.setdefault("MUJOCO_GL", "egl")
    image = render_initial_posture(args.camera, args.width, args.height)
    _write_png(image, args.out)
    print(f"wrote {args.out} ({args.width}x{args.height}, camera {args.camera})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
