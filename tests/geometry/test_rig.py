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


def _rot(axis, deg):
    from f2f_track.geometry.se3 import so3_exp

    a = np.asarray(axis, dtype=float)
    return so3_exp(np.radians(deg) * a / np.linalg.norm(a))


@pytest.mark.parametrize(("R", "T", "match"), [
    (np.eye(2), [-0.1, 0, 0], "3x3 rotation"),
    (_rot([0, 1, 0], 50.0), [-0.1, 0, 0], "turned 50.0 deg"),
    (_rot([1, 0, 0], 60.0), [-0.1, 0, 0], "turned 60.0 deg"),
    (np.eye(3), [-0.1, 0.1, 0], "vertical baseline"),
    (np.eye(3), [-0.1, -0.1, 0], "vertical baseline"),
    (np.eye(3), [-0.5e-3, 0, 0], "not a stereo rig's"),
    (np.eye(3), [-100.01, 0, 0], "not a stereo rig's"),
])  # fmt: skip
def test_extrinsics_that_are_no_stereo_pair_are_refused_saying_why(R, T, match):
    with pytest.raises(CalibrationError, match=match) as err:
        StereoRig(CAM, CAM, R, T)
    assert err.value.field in ("R", "T")


def test_a_half_turn_is_refused_even_where_its_trace_rounds_below_minus_one():
    rng = np.random.default_rng(0)
    axes = [a / np.linalg.norm(a) for a in rng.normal(size=(50, 3))]
    R = next(R for R in (_rot(a, 180.0) for a in axes) if (np.trace(R) - 1) / 2 < -1)
    with pytest.raises(CalibrationError, match="turned 180.0 deg"):
        StereoRig(CAM, CAM, R, [-0.1, 0, 0])


@pytest.mark.parametrize("T", [[-1e-3, 0, 0], [-100.0, 0, 0], [-0.1, 0.0999, 0.05]])
def test_baselines_at_the_limits_are_a_stereo_pair(T):
    assert StereoRig(CAM, CAM, np.eye(3), T).baseline_m == pytest.approx(np.linalg.norm(T))


def test_extrinsics_are_kept_as_read_only_float_copies_and_t_may_be_a_column():
    R_in, T_in = np.eye(3, dtype=int), np.array([[-1], [0], [0]]) / 10  # OpenCV gives T as 3x1
    rig = StereoRig(CAM, CAM, R_in, T_in)
    assert rig.R.dtype == rig.T.dtype == np.float64 and rig.T.shape == (3,)
    T_in[0, 0] = -0.5
    assert rig.T[0] == -0.1 and rig.R is not R_in
    for a in (rig.R, rig.T):
        with pytest.raises(ValueError, match="read-only"):
            a[0] = 0.0


def test_rigs_are_equal_only_in_every_parameter():
    base = StereoRig(CAM, CAM, np.eye(3), [-0.1, 0, 0])
    other_cam = Camera(CAM.K, [-0.1, 0.02, 0, 0], CAM.size)
    assert base == StereoRig(CAM, CAM, np.eye(3), [-0.1, 0, 0]) and base != "rig"
    for rig in (StereoRig(other_cam, CAM, np.eye(3), [-0.1, 0, 0]), StereoRig(CAM, other_cam, np.eye(3), [-0.1, 0, 0]),
                StereoRig(CAM, CAM, _rot([0, 1, 0], 1.0), [-0.1, 0, 0]), StereoRig(CAM, CAM, np.eye(3), [-0.2, 0, 0])):  # fmt: skip
        assert base != rig and rig != base


def test_the_rectification_check_refuses_what_opencv_did_not_rectify():
    from f2f_track.geometry.rig import Rectification, _check_rectification

    def rect(P1=None, P2=None, R1=None, f=500.0, b=0.1):
        P1_ = np.array([[f, 0, 320, 0], [0, f, 240, 0], [0, 0, 1, 0]]) if P1 is None else P1
        P2_ = np.array([[f, 0, 320, -b * f], [0, f, 240, 0], [0, 0, 1, 0]]) if P2 is None else P2
        return Rectification(np.eye(3) if R1 is None else R1, np.eye(3), P1_, P2_)

    bad = np.full((3, 4), np.nan)
    for r in (rect(P1=bad), rect(P2=bad), rect(R1=np.full((3, 3), np.nan))):
        with pytest.raises(CalibrationError, match="non-finite"):
            _check_rectification(r, 0.1)
    for r, b in ((rect(f=0.0), 0.1), (rect(f=-500.0), 0.1), (rect(b=0.1 + 1.1e-6), 0.1), (rect(b=1.5 + 1.6e-6), 1.5),
                 (rect(b=0.1 - 1.1e-6), 0.1)):  # fmt: skip
        with pytest.raises(CalibrationError, match="does not rectify"):
            _check_rectification(r, b)
    for r, b in ((rect(b=0.1 + 0.9e-6), 0.1), (rect(b=1.5 + 1.4e-6), 1.5), (rect(f=0.5), 0.1)):
        _check_rectification(r, b)  # within 1e-6 of the baseline (relative above 1 m); any positive focal


@pytest.mark.parametrize("factor", [1 / 1200, 1 / 1600])
def test_scaled_refuses_a_size_whole_on_one_axis_only(strong_rig, factor):
    with pytest.raises(ValueError, match="whole pixels"):
        strong_rig.scaled(factor)
