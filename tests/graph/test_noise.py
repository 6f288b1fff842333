"""Noise models built from named sigmas: each would fail the test if a sign, an order or a
square root were wrong.

Assumptions: GTSAM's Pose3 tangent order, rotation before translation (docs/conventions.md).
"""

import numpy as np
import pytest

from f2f_track.graph import noise


def test_the_random_walk_pose_noise_is_rotation_first():
    model = noise.pose_random_walk(0.01, 0.5, np.eye(6))
    np.testing.assert_allclose(np.diag(model.covariance()), [1e-4] * 3 + [0.25] * 3, rtol=1e-6)


def test_pixel_and_point_noise_have_their_documented_sigmas():
    np.testing.assert_allclose(noise.stereo_px(2.0).sigmas(), [2.0, 2.0, 2.0 / np.sqrt(2.0)])  # v: mean of 2 views
    np.testing.assert_allclose(noise.mono_px(1.5).sigmas(), [1.5, 1.5])
    np.testing.assert_allclose(noise.point_random_walk(0.01).sigmas(), [0.01] * 3)
    np.testing.assert_allclose(noise.isotropic(4, 0.3).sigmas(), [0.3] * 4)
    np.testing.assert_allclose(noise.diagonal([1, 2, 3]).sigmas(), [1.0, 2.0, 3.0])
    C = np.array([[4.0, 1.0], [1.0, 9.0]])
    np.testing.assert_allclose(noise.covariance(C).covariance(), C, rtol=1e-12)


def test_robust_kernels_down_weight_large_residuals_as_named():
    base = noise.isotropic(2, 1.0)
    assert noise.robust(base, "none", 1.345) is base
    huber, cauchy = noise.robust(base, "huber", 1.345), noise.robust(base, "cauchy", 2.0)
    assert huber.robust().weight(0.5) == 1.0 and huber.robust().weight(5.0) == pytest.approx(1.345 / 5.0)
    assert cauchy.robust().weight(5.0) == pytest.approx(1.0 / (1.0 + (5.0 / 2.0) ** 2))
    np.testing.assert_allclose(huber.noise().sigmas(), [1.0, 1.0])
    with pytest.raises(KeyError):
        noise.robust(base, "tukey", 4.0)


def test_a_still_diver_is_still_a_valid_noise_model():
    """Zero motion sigmas (a diver held still) keep a positive-definite covariance: a jitter is
    added, never taken away."""
    for model in (noise.pose_random_walk(0.0, 0.0, np.eye(6)), noise.twist_change(0.0, 0.0, np.eye(6), 0.07, 0.07)):
        cov = model.covariance()
        assert np.isfinite(cov).all() and np.linalg.eigvalsh(cov).min() > 0
    W, W_slow = noise.motion_whiteners(0.0, 0.0, np.eye(6), 0.07, 0.07, None, np.zeros((6, 6)), 0.0, 0.0)
    assert np.isfinite(W).all() and np.isfinite(W_slow).all()


def test_the_extra_covariance_adds_to_the_random_walk():
    extra = np.diag([1e-3] * 3 + [4e-3] * 3)
    model = noise.pose_random_walk(0.01, 0.5, np.eye(6), extra)
    np.testing.assert_allclose(np.diag(model.covariance()), [1e-4 + 1e-3] * 3 + [0.25 + 4e-3] * 3, rtol=1e-6)
