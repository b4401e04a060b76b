"""Test-wide settings: headless GL and the shared YCB scans folder."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")


YCB_DIR = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "ycb"


@pytest.fixture(scope="session")
def ycb_dir() -> Path:
    """The real YCB scans (../shared/data/ycb); tests that need them skip where it is absent."""
    if not YCB_DIR.is_dir():
        pytest.skip(f"YCB scans not found at {YCB_DIR} (see shared/data/ycb/NOTICE.md)")
    return YCB_DIR


VGN_WEIGHTS = YCB_DIR.parent / "vgn" / "vgn_conv.pth"


@pytest.fixture(scope="session")
def vgn_weights() -> Path:
    """VGN's published weights (../shared/data/vgn/vgn_conv.pth); tests skip where it is absent."""
    if not VGN_WEIGHTS.is_file():
        pytest.skip(f"VGN weights not found at {VGN_WEIGHTS} (see shared/data/vgn/NOTICE.md)")
    return VGN_WEIGHTS
