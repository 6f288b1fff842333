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


def _shared_data() -> Path:
    """``../shared/data`` beside the checkout, or beside a folder above it (a copy of the
    checkout inside it, as the mutation runs make, finds the same data)."""
    for parent in REPO.parents:
        if (parent / "shared" / "data").is_dir():
            return parent / "shared" / "data"
    return REPO.parent / "shared" / "data"


SHARED_DATA = _shared_data()
SHARED_CALIB = SHARED_DATA / "calib-real"
PEOPLE = SHARED_DATA / "people-dev"
PEOPLE_LABELS = {
    "ochuman": "ochuman/test_ochuman.json",
    "crowdpose": "crowdpose/test_crowdpose.json",
    "aic": "aic/test_aic.json",
    "posetrack18": "posetrack18/annotations/test_posetrack18_val.json",
}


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


@pytest.fixture(scope="session")
def people_dev() -> list:
    """The 28 real labelled people of ../shared/data/people-dev (skips where it is absent)."""
    from f2f_track.io.labels import read_coco_keypoints

    if not PEOPLE.is_dir():
        pytest.skip("../shared/data/people-dev is not present")
    return [p for name, f in PEOPLE_LABELS.items() for p in read_coco_keypoints(PEOPLE / f, PEOPLE / name)]


@pytest.fixture(scope="module")
def bright_spot_detector(tmp_path_factory):
    """A detector that finds every keypoint on the brightest cell (:func:`tests.image_fixtures.spot_model`)."""
    pytest.importorskip("onnx")
    from f2f_track.detect import load_detector
    from tests.image_fixtures import spot_model

    return load_detector(spot_model(tmp_path_factory.mktemp("model")))


@pytest.fixture(scope="module")
def folders(tmp_path_factory) -> Path:
    """Folders of stereo PNGs of :func:`tests.image_fixtures.square_frames`."""
    from tests.image_fixtures import write_folders

    return write_folders(tmp_path_factory.mktemp("images"))
