"""One test per formula that would fail if a sign, an index, an order or a square root were
wrong: the ones a mutation campaign (issue 12) found no test for.

Assumptions: conventions of docs/conventions.md (rotation before translation in covariances,
left optical frame, likelihood-weighted pixel noise sigma / likelihood**power).
"""

import numpy as np
import pytest

from f2f_track import per_frame_setpoint
from f2f_track.anthropometry import mean_shape
from f2f_track.baselines.kalman import KalmanBaseline, KalmanConfig
from f2f_track.graph import noise
from f2f_track.ibvs.setpoint import setpoint
from f2f_track.sim.frames import project_stereo
from f2f_track.tracker.config import NoiseConfig
from f2f_track.tracker.geometry import PixelNoise


def test_a_detections_sigma_grows_with_the_square_root_of_one_over_its_likelihood():
    pn = PixelNoise(NoiseConfig(sigma_px=2.0, likelihood_power=0.5, pcutoff=0.05), px_scale=1.5)
    assert pn.sigma_rect(1.0) == pytest.approx(3.0)
    assert pn.sigma_rect(0.25) == pytest.approx(6.0)  # 1/sqrt(0.25) = 2, not 1/0.25 = 4
    assert pn.sigma_rect(0.01) == pytest.approx(3.0 / np.sqrt(0.05))  # held at the cut-off


def test_the_random_walk_pose_noise_is_rotation_first():
    model = noise.pose_random_walk(0.01, 0.5, np.eye(6))
    np.testing.assert_allclose(np.diag(model.covariance()), [1e-4] * 3 + [0.25] * 3, rtol=1e-6)


def test_the_kalman_depth_variance_is_the_stereo_formula(paper_rig):
    """Z = f B / d, so sigma_Z = Z^2 / (f B) sigma_d with sigma_d = sqrt(2) sigma_px."""
    kb = KalmanBaseline(paper_rig, KalmanConfig(sigma_px=2.0))
    rect = paper_rig.rectification
    Z = 3.0
    P = rect.R1.T @ np.array([0.0, 0.0, Z])  # on the rectified optical axis
    C = rect.R1 @ kb._measurement_cov(P) @ rect.R1.T
    sigma_z = Z**2 / (rect.f_px * rect.baseline_m) * np.sqrt(2.0) * 2.0
    assert np.sqrt(C[2, 2]) == pytest.approx(sigma_z, rel=1e-9)
    assert np.sqrt(C[0, 0]) == pytest.approx(Z * 2.0 / rect.f_px, rel=1e-9)  # lateral: Z sigma / f


def test_the_setpoint_keeps_each_keypoints_own_depth(paper_rig):
    shape = mean_shape()
    sp = setpoint(shape, paper_rig.left, 2.0)
    np.testing.assert_array_equal(sp.depth_m, sp.P_cam[:, 2])
    assert sp.depth_m.mean() == pytest.approx(2.0)  # the centroid at the standoff
    # facing the camera, the chest's normal (body +z) points back along the optical axis
    np.testing.assert_allclose(sp.depth_m - 2.0, -(shape[:, 2] - shape[:, 2].mean()), atol=1e-12)
    assert np.ptp(sp.depth_m) > 0.05


def test_the_per_frame_features_are_the_left_images(paper_rig):
    P = setpoint(mean_shape(), paper_rig.left, 2.5).P_cam
    left, right = project_stereo(paper_rig, P)
    est = per_frame_setpoint(paper_rig, left, right)
    np.testing.assert_allclose(est.features_px, left[:, :2])
    assert not np.allclose(est.features_px, right[:, :2])
