"""StereoRig: validation, properties, rectification, scaling."""

import cv2
import numpy as np
import pytest

from f2f_track import CalibrationError, Camera, StereoRig

CAM = Camera([[500.0, 0, 320], [0, 500, 240], [0, 0, 1]], [-0.1, 0.01, 0, 0], (640, 480))


def test_properties(strong_rig):
    assert strong_rig.size == (1600, 1200)
    assert strong_rig.baseline_m == pytest.approx(0.091, abs=1e-12)
    np.testing.assert_array_equal(strong_rig.K_left, strong_rig.left.K)
    M = strong_rig.camL2camR
    np.testing.assert_array_equal(M[:3, :3], strong_rig.R)
    np.testing.assert_array_equal(M[:3, 3], strong_rig.T)


def test_strong_rig_is_as_documented(strong_rig):
    angle = np.degrees(np.linalg.norm(cv2.Rodrigues(strong_rig.rectification.R1)[0]))
    assert 5.5 < angle < 7.0
    assert strong_rig.left.D[0] == pytest.approx(-0.28)


def test_rectification_aligns_baseline(strong_rig):
    rect = strong_rig.rectification
    # the right camera centre, in rectified-left coordinates, lies on +x at the baseline
    centre_right_in_left = -strong_rig.R.T @ strong_rig.T
    np.testing.assert_allclose(rect.R1 @ centre_right_in_left, [strong_rig.baseline_m, 0, 0], atol=1e-12)
    np.testing.assert_allclose(rect.R2 @ strong_rig.R @ rect.R1.T, np.eye(3), atol=1e-12)
    assert rect.baseline_m == pytest.approx(strong_rig.baseline_m, rel=1e-12)


@pytest.mark.parametrize(
    ("R", "T", "match"),
    [
        (np.eye(3) * 1.01, [-0.1, 0, 0], "not a rotation"),
        (np.diag([1.0, 1.0, -1.0]), [-0.1, 0, 0], "not a rotation"),
        (np.eye(3), [0, 0, 0], "zero baseline"),
        (np.eye(3), [0.01, -0.1, 0], "vertical baseline"),
        (np.eye(3), [0.1, 0, 0], "swap them"),
        (np.eye(3), [np.nan, 0, 0], "finite"),
    ],
)
def test_invalid_extrinsics(R, T, match):
    with pytest.raises(CalibrationError, match=match):
        StereoRig(CAM, CAM, R, T)


def test_sizes_must_match():
    other = Camera(CAM.K, CAM.D, (1280, 720))
    with pytest.raises(CalibrationError, match="image size"):
        StereoRig(CAM, other, np.eye(3), [-0.1, 0, 0])


def test_scaled_to_paper_resolution(strong_rig, paper_rig, rng):
    small = strong_rig.scaled(0.4)
    assert small.size == (640, 480) and small == paper_rig
    P = np.column_stack([rng.uniform(-0.4, 0.4, (10, 2)), np.full(10, 2.0)])
    np.testing.assert_allclose(small.left.project(P), (strong_rig.left.project(P) + 0.5) * 0.4 - 0.5, atol=1e-9)


@pytest.mark.parametrize("factor", [0.0, -1.0, 0.333])
def test_scaled_rejects_bad_factor(strong_rig, factor):
    with pytest.raises(ValueError, match="whole pixels"):
        strong_rig.scaled(factor)
