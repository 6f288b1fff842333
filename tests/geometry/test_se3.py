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


@pytest.mark.parametrize("seed", range(3))
def test_pose_adjoint_is_gtsams(seed):
    from f2f_track.geometry.se3 import pose_adjoint

    T = exp_twist(np.random.default_rng(seed).normal(size=6))
    np.testing.assert_allclose(pose_adjoint(T), gtsam.Pose3(T).AdjointMap(), atol=1e-12)
    np.testing.assert_array_equal(pose_adjoint(np.eye(4, dtype=int)), np.eye(6))


@pytest.mark.parametrize("seed", range(3))
def test_the_vehicle_twist_moves_the_camera_it_carries_with_the_camera_twist(seed):
    """Move the vehicle with the returned twist for a short dt: the camera mounted on it
    (``cam2vehicle``) moves, in its own axes, with the camera twist asked for."""
    from f2f_track.geometry.se3 import twist_to_vehicle

    rng = np.random.default_rng(seed)
    cam2vehicle = exp_twist(rng.normal(size=6))
    twist_cam = rng.normal(size=6)
    twist_vehicle = twist_to_vehicle(twist_cam, cam2vehicle)
    dt = 1e-6
    cam_motion = np.linalg.inv(cam2vehicle) @ exp_twist(twist_vehicle, dt) @ cam2vehicle
    np.testing.assert_allclose(log_twist(cam_motion) / dt, twist_cam, atol=1e-6)


def test_tiny_rotations_keep_every_term():
    """Below the small-angle switch (1e-9 rad) the translation still turns by W v / 2, and the
    logarithm of a 1e-7 rad rotation about a skew axis returns every component."""
    xi = np.array([3e3, -2e3, 1e3, 4e-10, -3e-10, 5e-10])
    np.testing.assert_allclose(exp_twist(xi), gtsam.Pose3.Expmap(to_gtsam_order(xi)).matrix(), rtol=0, atol=1e-12)
    w = np.array([0.6e-7, -0.5e-7, 0.4e-7])
    T = gtsam.Pose3(gtsam.Rot3.Expmap(w), np.array([0.1, 0.2, 0.3])).matrix()
    np.testing.assert_allclose(log_twist(T)[3:], w, rtol=1e-9, atol=0)


def test_the_logarithm_of_a_rotation_rounded_past_the_identity_is_finite():
    T = np.eye(4)
    T[[0, 1, 2], [0, 1, 2]] += 2e-16  # a trace of 3 + 6e-16: arccos of slightly more than 1
    assert (np.trace(T[:3, :3]) - 1) / 2 > 1
    np.testing.assert_allclose(log_twist(T), 0.0, atol=1e-12)
