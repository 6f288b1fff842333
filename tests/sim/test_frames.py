"""Synthetic stereo detections."""

import numpy as np
import pytest

from f2f_track.anthropometry import mean_shape
from f2f_track.geometry.body import transform_points
from f2f_track.sim.frames import add_pixel_noise, project_stereo, sway_sequence
from f2f_track.sim.poses import CANONICAL_POSES, canonical_body2cam


def test_poses_are_rotations():
    for R in CANONICAL_POSES.values():
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-15)
        assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-12)  # exactly 1 for the axis-aligned poses


def test_projection_marks_points_outside_the_image(paper_rig):
    P = transform_points(canonical_body2cam("upright_facing", 2.0), mean_shape())
    P[0, 0] = 5.0  # far to the right
    left, right = project_stereo(paper_rig, P)
    assert np.isnan(left[0]).all() and np.isnan(right[0]).all()
    assert np.isfinite(left[1:]).all() and (left[1:, 2] == 1).all()


def test_noise_has_the_requested_spread(rng):
    det = np.zeros((6, 3))
    samples = np.stack([add_pixel_noise(det, rng, 3.0) for _ in range(2000)])
    assert abs(samples[..., :2].std() - 3.0) < 0.1
    assert (samples[..., 2] == 0).all()


def test_sway_sequence_moves_the_body_rigidly():
    shape = mean_shape()
    seq = sway_sequence(shape, canonical_body2cam("upright_facing", 2.5), 4.0, 10.0)
    assert seq.P_cam.shape == (40, 6, 3) and np.ptp(seq.body2cam[:, 0, 3]) > 0.05
    d = np.linalg.norm(seq.P_cam[:, 2] - seq.P_cam[:, 5], axis=1)
    np.testing.assert_allclose(d, np.linalg.norm(shape[2] - shape[5]))
