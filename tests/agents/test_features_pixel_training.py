"""Pixel-mode smoke runs of the training CLI: a few hundred steps per encoder write outputs."""

from __future__ import annotations

import csv
import importlib
import json
from pathlib import Path

import gymnasium as gym
import pytest
import torch
from resprect_agent.features import VisionTransformer, ViTShape, save_mvp_checkpoint

STEPS = 200


def pixel_training_missing() -> str | None:
    """Why the pixel-mode CLI cannot run here (None when it can)."""
    try:
        env_package = importlib.import_module("icub_grasp_env")
    except ImportError as err:
        return f"icub_grasp_env not importable: {err}"
    if "ICubGrasp-v0" not in gym.registry:
        return f"ICubGrasp-v0 is not registered (icub_grasp_env from {list(env_package.__path__)})"
    try:
        train = importlib.import_module("resprect_agent.train")
    except ImportError as err:
        return f"resprect_agent.train not importable: {err}"
    if "--features" not in train.parser().format_help():
        return "resprect_agent.train has no --features option"
    return None


@pytest.fixture
def tiny_mae_weights(tmp_path: Path) -> Path:
    """A tiny random ViT in MVP's checkpoint layout (stands in for vitl-256-mae-egosoup.pth)."""
    torch.manual_seed(0)
    shape = ViTShape(embed_dim=64, depth=1, num_heads=1, patch_size=16, img_size=64)
    return save_mvp_checkpoint(VisionTransformer(shape), tmp_path / "tiny-mae.pth")


@pytest.fixture
def torch_threads_restored():
    """The run sets torch's thread count (1: fastest on a loaded machine); put it back after."""
    threads = torch.get_num_threads()
    yield
    torch.set_num_threads(threads)


@pytest.mark.slow
@pytest.mark.usefixtures("torch_threads_restored")
@pytest.mark.parametrize(("features", "feature_dim"), [("small", 256), ("mae", 64)])
def test_pixel_training_run_writes_its_outputs(
    features: str, feature_dim: int, tmp_path: Path, tiny_mae_weights: Path
) -> None:
    reason = pixel_training_missing()
    if reason:
        pytest.skip(reason)
    from resprect_agent.train import main

    out = tmp_path / f"run-{features}"
    argv = [
        "--method", "sac", "--preset", "cpu", "--features", features,
        "--total-timesteps", str(STEPS), "--max-episode-steps", "50", "--out", str(out),
        "--device", "cpu", "--no-progress",
        "--set", "eval_every=100", "--set", "eval_episodes=1", "--set", "checkpoint_every=200",
        "--set", "log_every=50", "--set", "buffer_size=1000", "--set", "batch_size=32",
        "--set", "hidden_sizes=64,64", "--set", "gradient_steps=1", "--set", "torch_threads=1",
    ]  # fmt: skip
    if features == "mae":
        argv += ["--weights", str(tiny_mae_weights)]
    assert main(argv) == 0
    config = json.loads((out / "config.json").read_text())
    assert config["env"]["features"] == features
    with (out / "metrics.csv").open() as stream:
        rows = list(csv.DictReader(stream))
    assert [int(row["timesteps"]) for row in rows] == [0, 100, 200]
    assert all(float(row["episode_length"]) > 0 for row in rows)
    layout = torch.load(out / "checkpoints" / "last.pt", weights_only=False)["spaces"]["obs"]
    assert layout["flare"] == [5 * feature_dim]
    assert "pixels" not in layout  # the replay buffer holds the flare vector, not images
