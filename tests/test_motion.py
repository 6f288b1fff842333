"""Camera ego-motion: checks that refuse with a reason, composition across skipped frames.

Assumptions: cam2prevcam maps the current left optical frame into the previous one; covariance
rotation first (docs/conventions.md).
"""

import numpy as np
import pytest

from f2f_track.geometry.se3 import exp_twist
from f2f_track.motion import CameraMotion, MotionAccumulator, MotionLimits, check_camera_motion

LIMITS = MotionLimits()
COV = np.eye(6) * 1e-4


def test_a_small_rigid_motion_passes():
    T = exp_twist([0.02, 0.0, 0.01, 0.0, 0.03, 0.0])
    motion, reason = check_camera_motion((T, COV), 1 / 15, LIMITS)
    assert reason == "" and isinstance(motion, CameraMotion)
    np.testing.assert_array_equal(motion.cam2prevcam, T)
    bare, _ = check_camera_motion(T, 1 / 15, LIMITS)  # a bare 4x4 gets the default covariance
    np.testing.assert_allclose(np.diag(bare.covariance), [1e-4] * 6)


@pytest.mark.parametrize(
    ("value", "match"),
    [
        ((np.diag([1.0, 1.0, 2.0, 1.0]), COV), "not a rigid transform"),
        ((np.diag([1.0, 1.0, -1.0, 1.0]), COV), "not a rigid transform"),  # a reflection
        ((np.full((4, 4), np.nan), COV), "not finite"),
        ((exp_twist([10.0, 0, 0, 0, 0, 0]), COV), "absurd"),  # 10 m in one frame
        ((exp_twist([0, 0, 0, 0, 2.0, 0]), COV), "absurd"),  # 115 degrees in one frame
        ((np.eye(4), -COV), "positive definite"),
        ((np.eye(3), COV), "shapes"),
        (("a", COV), "not a 4x4"),
        ((np.eye(4), np.full((6, 6), 1e400)), "not finite"),
    ],
)
def test_bad_motions_are_refused_with_a_reason(value, match):
    motion, reason = check_camera_motion(value, 1 / 15, LIMITS)
    assert motion is None
    assert match in reason


def test_accumulator_composes_and_forgets_on_an_unknown_call():
    A, B = exp_twist([0.1, 0, 0, 0, 0, 0.2]), exp_twist([0, 0.1, 0, 0.1, 0, 0])
    acc = MotionAccumulator()
    acc.add(CameraMotion(A, COV))
    assert acc.take() is None  # nothing before the first frame used
    acc.add(CameraMotion(A, COV))
    acc.add(CameraMotion(B, COV))
    out = acc.take()
    np.testing.assert_allclose(out.cam2prevcam, A @ B)
    assert np.trace(out.covariance) > np.trace(COV)  # two motions' worth of uncertainty
    acc.add(CameraMotion(A, COV))
    acc.add(None)
    assert acc.take() is None
    acc.add(CameraMotion(B, COV))
    np.testing.assert_allclose(acc.take().cam2prevcam, B)


def test_the_commanded_twist_integrated_is_a_usable_camera_motion():
    from f2f_track.geometry.se3 import exp_twist
    from f2f_track.motion import commanded_camera_motion

    twist = np.array([0.2, 0.0, -0.1, 0.0, 0.3, 0.0])  # linear first, the camera's own axes
    motion = commanded_camera_motion(twist, 0.1, rel_sigma=0.5)
    np.testing.assert_allclose(motion.cam2prevcam, exp_twist(twist, 0.1))
    sigma = np.sqrt(np.diag(motion.covariance))  # rotation first
    np.testing.assert_allclose(sigma[[1, 3, 5]], 0.5 * np.array([0.03, 0.02, 0.01]) + 1e-3, rtol=1e-6)
    np.testing.assert_allclose(sigma[[0, 2, 4]], 1e-3)
    checked, reason = check_camera_motion(motion, 0.1, MotionLimits())
    assert checked is not None and reason == ""
    still = commanded_camera_motion(np.zeros(6), 0.1)
    np.testing.assert_allclose(still.cam2prevcam, np.eye(4))
    for bad in ([np.nan] * 6, [0.1] * 5):
        with pytest.raises(ValueError, match="twist_cam"):
            commanded_camera_motion(bad, 0.1)
    with pytest.raises(ValueError, match="dt_s"):
        commanded_camera_motion(twist, -0.1)
    with pytest.raises(ValueError, match="rel_sigma"):
        commanded_camera_motion(twist, 0.1, rel_sigma=-1.0)


def _rotation(rng, deg):
    from f2f_track.geometry.se3 import so3_exp

    axis = rng.normal(size=3)
    return so3_exp(np.radians(deg) * axis / np.linalg.norm(axis))


@pytest.mark.parametrize("seed", range(3))
def test_any_rotation_within_the_limits_passes_and_its_mirror_does_not(seed):
    rng = np.random.default_rng(seed)
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = _rotation(rng, 10.0), [0.02, -0.01, 0.03]
    assert np.abs(T[:3, :3]).min() > 1e-3  # every entry of the rotation matters
    motion, reason = check_camera_motion((T, COV), 1 / 15, LIMITS)
    assert reason == "" and motion is not None
    mirror = T.copy()
    mirror[:3, :3] = -T[:3, :3]  # orthonormal, det -1
    assert check_camera_motion((mirror, COV), 1 / 15, LIMITS) == (None, NOT_RIGID)


NOT_RIGID = "not a rigid transform (rotation not orthonormal, or last row not 0 0 0 1)"


def test_the_reasons_are_exactly_these():
    assert check_camera_motion((np.full((4, 4), np.nan), COV), 1 / 15, LIMITS) == (None, "not finite")
    assert check_camera_motion((np.eye(4), -COV), 1 / 15, LIMITS) == (None, "covariance not symmetric positive definite")
    assert check_camera_motion((np.diag([1.0, 1.0, 2.0, 1.0]), COV), 1 / 15, LIMITS) == (None, NOT_RIGID)


def test_a_motion_may_be_nested_lists_or_integers_and_comes_back_as_floats():
    T = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
    for value in (T, tuple(tuple(r) for r in T), (T, np.eye(6, dtype=int))):
        motion, reason = check_camera_motion(value, 1 / 15, LIMITS)
        assert reason == "", value
        assert motion.cam2prevcam.dtype == motion.covariance.dtype == np.float64


def test_the_covariance_must_be_symmetric_to_a_relative_1e_9():
    cov = np.diag([0.04] * 6)  # 20 cm / 0.2 rad: symmetric, larger than the tolerance's floor
    assert check_camera_motion((np.eye(4), cov), 1 / 15, LIMITS)[1] == ""
    for asym in (1e-9, 1e-6):
        bad = cov.copy()
        bad[0, 1] += asym
        assert check_camera_motion((np.eye(4), bad), 1 / 15, LIMITS)[1] == "covariance not symmetric positive definite"
    ok = cov.copy()
    ok[0, 1] += 1e-12  # within 1e-12 + 1e-9 * 0.04
    assert check_camera_motion((np.eye(4), ok), 1 / 15, LIMITS)[1] == ""


@pytest.mark.parametrize("axis", range(3))
def test_a_translation_along_any_axis_past_the_speed_limit_is_absurd(axis):
    """3 m/s for 1/15 s plus 0.1 s of slack is 0.5 m."""
    for dist, absurd in ((0.45, False), (0.55, True)):
        T = np.eye(4)
        T[axis, 3] = -dist
        _, reason = check_camera_motion((T, COV), 1 / 15, LIMITS)
        assert reason.startswith("absurd") == absurd, (axis, dist, reason)


def test_a_turn_past_the_rate_limit_is_absurd_whatever_its_axis(rng):
    """3 rad/s for 1/15 s plus 0.1 s of slack is 0.5 rad (28.6 degrees)."""
    for deg, absurd in ((25.0, False), (32.0, True), (180.0, True)):
        T = np.eye(4)
        T[:3, :3] = _rotation(rng, deg)
        _, reason = check_camera_motion((T, COV), 1 / 15, LIMITS)
        assert reason.startswith("absurd") == absurd, (deg, reason)


def test_rounding_past_the_identity_or_a_half_turn_never_raises():
    from f2f_track.geometry.se3 import so3_exp

    T = np.eye(4)
    T[[0, 1, 2], [0, 1, 2]] += 2e-16  # a trace of 3 + 6e-16
    assert check_camera_motion((T, COV), 1 / 15, LIMITS)[1] == ""
    rng = np.random.default_rng(0)
    for a in rng.normal(size=(50, 3)):
        R = so3_exp(np.pi * a / np.linalg.norm(a))
        if (np.trace(R) - 1) / 2 < -1:
            break
    else:
        pytest.fail("no half turn rounds below -1")
    T = np.eye(4)
    T[:3, :3] = R
    assert check_camera_motion((T, COV), 1 / 15, LIMITS)[1].startswith("absurd")


def test_a_still_camera_and_exact_relative_errors():
    from f2f_track.motion import commanded_camera_motion, relative_error_motion

    still = commanded_camera_motion(np.zeros(6), 0.0)  # no time, no motion: the identity
    np.testing.assert_array_equal(still.cam2prevcam, np.eye(4))
    twist = np.array([0.2, 0.0, -0.1, 0.0, 0.3, 0.0])
    default = commanded_camera_motion(twist, 0.1)  # 30 % of each component, plus 1 mm / 1 mrad
    np.testing.assert_allclose(np.sqrt(np.diag(default.covariance)), [1e-3, 0.3 * 0.03 + 1e-3, 1e-3,
                                                                      0.3 * 0.02 + 1e-3, 1e-3, 0.3 * 0.01 + 1e-3],
                               rtol=1e-3)  # fmt: skip
    exact = relative_error_motion(exp_twist(twist, 0.1), 0.0)  # no relative error: only the floor
    np.testing.assert_allclose(np.sqrt(np.diag(exact.covariance)), 1e-3)
    with pytest.raises(ValueError, match="floor_sigma > 0"):
        relative_error_motion(np.eye(4), 0.1, 0.0)


def test_the_accumulator_counts_the_calls_of_its_interval():
    acc = MotionAccumulator()
    assert acc.calls == 0 and not acc.known
    acc.add(CameraMotion(np.eye(4), COV))
    acc.add(None)
    assert acc.calls == 2
    acc.take()
    assert acc.calls == 0 and acc.known
    assert acc.take() is None  # an interval with no call has no motion
    acc.add(CameraMotion(exp_twist([0.1, 0, 0, 0, 0, 0]), COV))
    assert acc.calls == 1 and acc.take() is not None
