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
