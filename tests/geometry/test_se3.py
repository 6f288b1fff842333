"""SE(3) exponential and logarithm in the IBVS order (linear first), against GTSAM's Pose3."""

import gtsam
import numpy as np
import pytest

from f2f_track.geometry.se3 import exp_twist, log_twist, so3_exp, to_gtsam_order


@pytest.mark.parametrize("seed", range(4))
def test_exp_matches_gtsam_and_log_inverts_it(seed):
    xi = np.random.default_rng(seed).normal(size=6)  # linear first
    T = exp_twist(xi, 0.5)
    np.testing.assert_allclose(T, gtsam.Pose3.Expmap(to_gtsam_order(xi) * 0.5).matrix(), atol=1e-12)
    np.testing.assert_allclose(log_twist(T), xi * 0.5, atol=1e-10)


def test_small_rotations_and_pure_translation():
    np.testing.assert_allclose(exp_twist([0.3, 0.0, -0.1, 0.0, 0.0, 0.0])[:3, 3], [0.3, 0.0, -0.1])
    xi = np.array([0.1, 0.0, 0.0, 1e-10, 0.0, 0.0])
    np.testing.assert_allclose(log_twist(exp_twist(xi)), xi, atol=1e-12)


def test_gtsam_order_swaps_the_halves():
    np.testing.assert_array_equal(to_gtsam_order(np.arange(6.0)), [3, 4, 5, 0, 1, 2])
    M = np.diag(np.arange(6.0))
    np.testing.assert_array_equal(np.diag(to_gtsam_order(M)), [3, 4, 5, 0, 1, 2])


def test_so3_exp_is_the_rotation_of_exp_twist():
    w = np.array([0.3, -0.2, 0.5])
    R = so3_exp(w)
    np.testing.assert_allclose(R, exp_twist(np.r_[0.0, 0.0, 0.0, w])[:3, :3], atol=1e-15)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(R @ w, w, atol=1e-12)  # the axis is kept
