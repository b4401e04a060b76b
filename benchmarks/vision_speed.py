"""Frames/s of the pixel pipeline (head-camera render + encode + Flare) per encoder, batch, dtype.

    MUJOCO_GL=egl python benchmarks/vision_speed.py                # CPU: ViT-L, small; b1, b8
    MUJOCO_GL=egl python benchmarks/vision_speed.py --device cuda  # where a GPU is lent

ViT-L has random weights in MVP's vitl-256-mae-egosoup shape (the speed does not depend on them).
Renders the iCub scene's head camera (icub_grasp_env.robot.scene_spec) when it builds, else a small
stand-in MuJoCo scene, at the env's default image size, shadows off as in the env.
"""

from __future__ import annotations

import argparse
import os
import time
from collections.abc import Callable

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco
import numpy as np
import torch
from resprect_agent.features import (
    VIT_SHAPES,
    FlareHistory,
    FrameEncoder,
    VisionTransformer,
    small_encoder,
    vit_encoder,
)
from resprect_agent.features.wrappers import encode_features

STAND_IN_SCENE = """
<mujoco>
  <visual><quality shadowsize="0"/></visual>
  <worldbody>
    <light pos="0 0 2"/>
    <geom type="plane" size="1 1 0.1" rgba="0.8 0.8 0.8 1"/>
    <geom type="box" pos="0 0 0.4" size="0.4 0.3 0.02" rgba="0.55 0.42 0.3 1"/>
    <body pos="0 0 0.5"><freejoint/><geom type="capsule" size="0.03 0.08" rgba="0.9 0.7 0.1 1"/>
    </body>
    <camera name="head_camera" pos="-0.5 0 0.9" xyaxes="0 -1 0 0.6 0 0.8"/>
  </worldbody>
</mujoco>
"""


def head_camera_model(height: int, width: int) -> tuple[mujoco.MjModel, str]:
    """The iCub scene (else the stand-in) with an offscreen buffer of at least height x width."""
    try:
        from icub_grasp_env.robot import scene_spec

        spec = scene_spec()
        spec.visual.global_.offheight = max(spec.visual.global_.offheight, height)
        spec.visual.global_.offwidth = max(spec.visual.global_.offwidth, width)
        return spec.compile(), "iCub scene (icub_grasp_env.robot.scene_spec)"
    except Exception as err:  # the env part is optional here: time a stand-in scene
        print(f"iCub scene unavailable ({type(err).__name__}: {err}); using a stand-in scene")
        return mujoco.MjModel.from_xml_string(STAND_IN_SCENE), "stand-in scene"


class FrameSource:
    """Renders head-camera frames of a model whose state moves a little between frames."""

    def __init__(self, model: mujoco.MjModel, height: int, width: int) -> None:
        self.model, self.data = model, mujoco.MjData(model)
        self.renderer = mujoco.Renderer(model, height, width)
        self.renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = False
        self.camera = (
            "head_camera"
            if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, "head_camera") >= 0
            else -1
        )
        mujoco.mj_forward(model, self.data)

    def frames(self, batch: int) -> np.ndarray:
        """`batch` new frames (B, H, W, 3), one mj_step apart."""
        out = []
        for _ in range(batch):
            mujoco.mj_step(self.model, self.data)
            self.renderer.update_scene(self.data, camera=self.camera)
            out.append(self.renderer.render())
        return np.stack(out)


def timed(fn: Callable[[], object]) -> tuple[object, float]:
    """fn() and its wall time in seconds."""
    start = time.perf_counter()
    result = fn()
    return result, time.perf_counter() - start


def measure(
    encoder: FrameEncoder, source: FrameSource, batch: int, min_seconds: float, min_reps: int
) -> dict[str, float]:
    """Frames/s of render, encode, Flare and all three, each from its fastest step (steady load
    from other processes on a shared machine only slows steps down)."""
    history = FlareHistory(batch, encoder.out_dim)
    steps: list[tuple[float, float, float]] = []
    while len(steps) < min_reps or sum(map(sum, steps)) < min_seconds:
        frames, t_render = timed(lambda: source.frames(batch))
        features, t_encode = timed(lambda f=frames: encode_features(encoder, f))
        _, t_flare = timed(lambda f=features, r=not steps: history.push(f, r))
        steps.append((t_render, t_encode, t_flare))
    best = [min(column) for column in zip(*steps, strict=True)]
    fps = {key: batch / t for key, t in zip(("render", "encode", "flare"), best, strict=True)}
    fps["pipeline"] = batch / min(map(sum, steps))
    return fps


def encoders(names: list[str], device: str, bf16: bool) -> dict[str, FrameEncoder]:
    """The encoders to time, by benchmark name."""
    out: dict[str, FrameEncoder] = {}
    for name in names:
        if name == "small":
            out[name] = small_encoder(device=device, bf16=bf16)
        else:
            torch.manual_seed(0)
            out[name] = vit_encoder(VisionTransformer(VIT_SHAPES[name]), device=device, bf16=bf16)
    return out


def main() -> None:
    """Print one row per (encoder, precision, batch)."""
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--device", default="cpu", help="torch device (cpu, cuda)")
    p.add_argument(
        "--encoders", default="vit_l,small", help="comma list of vit_l, vit_b, vit_s, small"
    )
    p.add_argument("--batches", default="1,8", help="comma list of batch sizes")
    p.add_argument("--precisions", default="fp32,bf16", help="comma list of fp32, bf16")
    p.add_argument("--size", default="224x224", help="camera frame HxW (the env's default 224x224)")
    p.add_argument("--min-seconds", type=float, default=2.0, help="least timed seconds per row")
    p.add_argument("--min-reps", type=int, default=2, help="fewest timed steps per row")
    p.add_argument("--threads", type=int, default=0, help="torch CPU threads (0: torch's default)")
    args = p.parse_args()
    if args.threads:
        torch.set_num_threads(args.threads)
    height, width = (int(v) for v in args.size.lower().split("x"))
    model, scene = head_camera_model(height, width)
    source = FrameSource(model, height, width)
    device = torch.device(args.device)
    gpu = torch.cuda.get_device_name(device) if device.type == "cuda" else ""
    print(
        f"{scene}, frames {height}x{width}; torch {torch.__version__} on {device} {gpu}"
        f"({torch.get_num_threads()} CPU threads)"
    )
    print(
        f"{'encoder':8} {'prec':5} {'batch':>5} {'render':>9} {'encode':>9} {'flare':>10} "
        f"{'pipeline':>9}  (frames/s)"
    )
    for precision in args.precisions.split(","):
        for name, encoder in encoders(
            args.encoders.split(","), args.device, precision == "bf16"
        ).items():
            encode_features(encoder, source.frames(1))  # warm-up: kernels, allocator, caches
            for batch in (int(b) for b in args.batches.split(",")):
                fps = measure(encoder, source, batch, args.min_seconds, args.min_reps)
                print(
                    f"{name:8} {precision:5} {batch:5d} {fps['render']:9.1f} {fps['encode']:9.2f} "
                    f"{fps['flare']:10.0f} {fps['pipeline']:9.2f}",
                    flush=True,
                )


if __name__ == "__main__":
    main()
