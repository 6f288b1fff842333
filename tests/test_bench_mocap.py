"""The data-only bound of the motion-capture bench: what the data alone allow."""

import numpy as np

from f2f_track.anthropometry import mean_shape
from f2f_track.app.bench import data_only_shape
from f2f_track.body import transform_points
from f2f_track.sim.frames import project_stereo
from f2f_track.sim.poses import axis_rotation, canonical_body2cam


def _frames(rig, shape, n=20):
    rng = np.random.default_rng(3)
    T, L, R = [], [], []
    for j in range(n):
        body2cam = canonical_body2cam("upright_facing", 2.5)
        body2cam[:3, :3] = axis_rotation(1, 0.3 * np.sin(j / 3.0)) @ body2cam[:3, :3]
        body2cam[:3, 3] += rng.normal(0.0, 0.05, 3)
        left, right = project_stereo(rig, transform_points(body2cam, shape))
        T.append(body2cam)
        L.append(left)
        R.append(right)
    return np.array(T), np.array(L), np.array(R)


def test_noise_free_data_give_the_true_shape(paper_rig):
    shape = mean_shape()
    T, left, right = _frames(paper_rig, shape)
    np.testing.assert_allclose(data_only_shape(paper_rig, left, right, T), shape, atol=1e-6)


def test_a_keypoint_never_seen_stays_unknown(paper_rig):
    shape = mean_shape()
    T, left, right = _frames(paper_rig, shape)
    left[:, 2] = np.nan  # the left shoulder hidden in every frame
    got = data_only_shape(paper_rig, left, right, T)
    assert np.isnan(got[2]).all() and np.isfinite(np.delete(got, 2, axis=0)).all()
