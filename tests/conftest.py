"""Shared fixtures.

Assumptions for every test: left optical frame x right, y down, z forward; metres and raw
(distorted) pixels; keypoints in f2f_track.KEYPOINTS order (docs/conventions.md).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from f2f_track import StereoRig
from f2f_track.io import load_rig

REPO = Path(__file__).resolve().parent.parent
CALIB = REPO / "calib"
SHARED_CALIB = REPO.parent / "shared" / "data" / "calib-real"


@pytest.fixture(scope="session")
def strong_rig() -> StereoRig:
    """9.1 cm, 1600x1200, k1 = -0.28, rectifying rotation of about 6 degrees."""
    return load_rig(CALIB / "aqua9_1600x1200.yaml")


@pytest.fixture(scope="session")
def paper_rig() -> StereoRig:
    return load_rig(CALIB / "paper_640x480.yaml")


@pytest.fixture(scope="session")
def fisheye_rig() -> StereoRig:
    return load_rig(CALIB / "wide6_1280x720.yaml")


@pytest.fixture()
def shared_calib() -> Path:
    if not SHARED_CALIB.is_dir():
        pytest.skip("../shared/data/calib-real is not present")
    return SHARED_CALIB


@pytest.fixture()
def rng() -> np.random.Generator:
    return np.random.default_rng(20261214)
