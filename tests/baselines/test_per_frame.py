"""The published per-frame method, end to end through a strongly distorted, rotated rig."""

import numpy as np
import pytest

from f2f_track import Estimate, KeypointError, per_frame_setpoint
from f2f_track.anthropometry import mean_shape, segment_stats, shape_from_segments
from f2f_track.geometry.body import body_frame, invert_transform, transform_points
from f2f_track.ibvs.setpoint import setpoint
from f2f_track.sim.frames import project_stereo
from f2f_track.sim.poses import CANONICAL_POSES, canonical_body2cam


def _shape(rng):
    return shape_from_segments(segment_stats("female").sample(rng))


@pytest.mark.parametrize("pose", CANONICAL_POSES)
@pytest.mark.parametrize("distance_m", [1.0, 2.0, 3.0])
def test_noise_free_setpoint_is_exact(strong_rig, pose, distance_m, rng):
    shape = _shape(rng)
    T_true = canonical_body2cam(pose, distance_m)
    P = transform_points(T_true, shape)
    est = per_frame_setpoint(strong_rig, *project_stereo(strong_rig, P), standoff_m=2.0, t_s=1.5)
    assert isinstance(est, Estimate) and est.status == "tracking" and est.t_s == 1.5
    # setpoint computed independently from the true 3-D points
    true_shape = transform_points(invert_transform(body_frame(P)), P)
    truth = setpoint(true_shape, strong_rig.left, 2.0)
    assert np.abs(est.setpoint_px - truth.px).max() < 1e-6
    np.testing.assert_allclose(est.setpoint_norm, truth.norm, atol=1e-9)
    np.testing.assert_allclose(est.body2cam[:3, :3], T_true[:3, :3], atol=1e-9)
    np.testing.assert_allclose(est.body2cam[:3, 3], T_true[:3, 3], atol=1e-6)
    np.testing.assert_allclose(est.shape_body, shape, atol=1e-6)
    np.testing.assert_allclose(est.depth_m, P[:, 2], atol=1e-6)
    assert est.covariance is None


def test_one_hidden_keypoint_gives_none(paper_rig):
    P = transform_points(canonical_body2cam("upright_facing", 2.0), mean_shape())
    left, right = project_stereo(paper_rig, P)
    assert per_frame_setpoint(paper_rig, left, right) is not None
    right[4, 2] = 0.049
    assert per_frame_setpoint(paper_rig, left, right, pcutoff=0.05) is None
    assert per_frame_setpoint(paper_rig, left, right, pcutoff=0.04) is not None
    left[0] = np.nan
    assert per_frame_setpoint(paper_rig, left, right, pcutoff=0.04) is None


def test_nose_bridge_anchor(paper_rig):
    P = transform_points(canonical_body2cam("upright_facing", 2.0), mean_shape())
    est = per_frame_setpoint(paper_rig, *project_stereo(paper_rig, P), anchor="nose_bridge")
    np.testing.assert_allclose(est.setpoint_norm[0], [0, 0], atol=1e-9)
    assert est.setpoint_depth_m[0] == pytest.approx(2.0, abs=1e-9)


def test_estimate_is_read_only(paper_rig):
    P = transform_points(canonical_body2cam("upright_facing", 2.0), mean_shape())
    est = per_frame_setpoint(paper_rig, *project_stereo(paper_rig, P))
    with pytest.raises(ValueError, match="read-only"):
        est.setpoint_px[0, 0] = 1.0


def test_bad_input(paper_rig):
    P = transform_points(canonical_body2cam("upright_facing", 2.0), mean_shape())
    left, right = project_stereo(paper_rig, P)
    left[1, 2] = 1.2
    with pytest.raises(KeypointError, match=r"left\[1, 2\]"):
        per_frame_setpoint(paper_rig, left, right)
    with pytest.raises(ValueError, match="standoff_m"):
        per_frame_setpoint(paper_rig, right, right, standoff_m=-2.0)


def test_absurd_depth_gives_none_not_an_exception(paper_rig):
    """A nose bridge mismatched to 0.5 m on a diver at 5 m makes a body that cannot be placed
    facing the camera at 2 m (its nose would be behind the camera): no estimate, no crash."""
    P = transform_points(canonical_body2cam("upright_facing", 5.0), mean_shape())
    left, right = project_stereo(paper_rig, P)
    P_near = P.copy()
    P_near[0] *= 0.5 / P[0, 2]  # same left pixel, near along its ray
    right[0] = project_stereo(paper_rig, P_near)[1][0]
    assert per_frame_setpoint(paper_rig, left, right, standoff_m=5.0) is not None
    assert per_frame_setpoint(paper_rig, left, right, depth_range_m=(0.2, 30.0)) is None


def test_the_per_frame_features_are_the_left_images(paper_rig):
    P = setpoint(mean_shape(), paper_rig.left, 2.5).P_cam
    left, right = project_stereo(paper_rig, P)
    est = per_frame_setpoint(paper_rig, left, right)
    np.testing.assert_allclose(est.features_px, left[:, :2])
    assert not np.allclose(est.features_px, right[:, :2])
