"""Factor builders: which variables each factor ties, with what noise, for what each frame shows.

Assumptions: keys from f2f_track.graph.keys (pose X(i), landmark L, head H(i), scale S(e));
GTSAM Pose3 tangents rotation first; the 640x480 example rig, a diver 2.5 m away facing it.
"""

import gtsam
import numpy as np
import pytest

from f2f_track.anthropometry import mean_shape, ratio_priors, segment_stats, torso_length
from f2f_track.geometry.body import transform_points
from f2f_track.geometry.stereo import triangulate
from f2f_track.graph import keys
from f2f_track.keypoints import LEFT_HIP, N_KEYPOINTS, NECK, NOSE_BRIDGE, RIGHT_HIP, RIGHT_SHOULDER
from f2f_track.sim.frames import project_stereo
from f2f_track.sim.poses import canonical_body2cam
from f2f_track.tracker import builders
from f2f_track.tracker.config import MotionConfig, NoiseConfig, ShapeConfig
from f2f_track.tracker.geometry import PixelNoise, RectifiedGeometry
from f2f_track.tracker.state import CameraStep, FrameRef


def test_the_nose_bridge_is_the_frames_head_and_the_torso_the_epochs():
    assert builders.keypoint_key(NOSE_BRIDGE, 7, 2) == keys.head(7)
    assert {builders.keypoint_key(k, 7, 2) for k in range(1, N_KEYPOINTS)} == {keys.landmark(2, k)
                                                                               for k in range(1, N_KEYPOINTS)}


def test_the_heads_walk_spreads_with_the_square_root_of_the_interval():
    cfg = ShapeConfig()
    f = builders.head_factor(cfg, FrameRef(3, 1.0), 4, 1.25)
    assert set(f.keys()) == {keys.head(3), keys.head(4)}
    np.testing.assert_allclose(f.noiseModel().sigmas(), cfg.head_drift_m_per_sqrt_s * 0.5 + 1e-6)


def _error(factor, values):
    return factor.error(values)


def test_the_gauge_fixes_the_frame_without_shaping_the_body():
    L = mean_shape()
    tight = builders.gauge_factors(L, 0)
    values = gtsam.Values()
    for k in (NECK, LEFT_HIP, RIGHT_SHOULDER):
        values.insert(keys.landmark(0, k), L[k])
    assert sum(f.error(values) for f in tight) == pytest.approx(0.0, abs=1e-12)
    along = (L[LEFT_HIP] - L[NECK]) / np.linalg.norm(L[LEFT_HIP] - L[NECK])
    values.update(keys.landmark(0, LEFT_HIP), L[LEFT_HIP] + 0.01 * along)  # a longer torso: (nearly) free
    longer = tight[1].error(values)
    across = np.cross(along, [0.0, 0.0, 1.0])
    values.update(keys.landmark(0, LEFT_HIP), L[LEFT_HIP] + 0.001 * across / np.linalg.norm(across))
    turned = tight[1].error(values)  # off the neck-hip line: the gauge's rotation is fixed
    assert turned > 10.0 and longer < 1e-3 * turned


def test_each_keypoint_is_a_stereo_factor_in_both_views_and_a_projection_factor_in_one(paper_rig):
    P = transform_points(canonical_body2cam("upright_facing", 2.5), mean_shape())
    left, right = project_stereo(paper_rig, P)
    left[NECK] = np.nan  # right view only
    right[RIGHT_HIP] = np.nan  # left view only
    pts = triangulate(paper_rig, left, right)
    geo = RectifiedGeometry(paper_rig)
    factors, n_stereo, n_mono = builders.measurement_factors(geo, PixelNoise(NoiseConfig(), geo.px_scale), 5, 1, pts,
                                                             left, right)  # fmt: skip
    assert (n_stereo, n_mono) == (4, 2) and len(factors) == 6
    by_key = {tuple(f.keys()): f for f in factors}
    neck, hip = by_key[(keys.pose(5), keys.landmark(1, NECK))], by_key[(keys.pose(5), keys.landmark(1, RIGHT_HIP))]
    assert isinstance(neck, gtsam.GenericProjectionFactorCal3_S2) and isinstance(hip, gtsam.GenericProjectionFactorCal3_S2)
    values = gtsam.Values()
    values.insert(keys.pose(5), gtsam.Pose3())
    for k in range(N_KEYPOINTS):
        values.insert(builders.keypoint_key(k, 5, 1), P[k])
    assert sum(f.error(values) for f in factors) < 1e-9  # each predicts what its view saw


def test_the_torso_length_prior_is_the_surveys_mean_with_its_spread_widened():
    cfg = ShapeConfig()
    stats = segment_stats(cfg.anthropometry_group)
    f = builders.torso_length_prior(cfg, keys.scale(0))
    values = gtsam.Values()
    values.insert(keys.scale(0), np.array([stats.mean[2]]))
    assert f.error(values) == pytest.approx(0.0, abs=1e-12)
    sigma = np.sqrt(stats.cov[2, 2]) * cfg.torso_prior_spread
    values.update(keys.scale(0), np.array([stats.mean[2] + sigma]))
    assert f.error(values) == pytest.approx(0.5, rel=1e-6)  # one sigma, inside Huber's quadratic part


def test_a_tracks_first_epoch_carries_the_bodys_priors_once(paper_rig):
    cfg = ShapeConfig()
    L = mean_shape()
    ratios = ratio_priors(cfg.anthropometry_group)
    with_torso = builders.body_priors(cfg, ratios, L, 0, 0, 0.05, torso_prior=True)
    without = builders.body_priors(cfg, ratios, L, 0, 0, 0.05, torso_prior=False)
    # the nose prior, the 3 gauge factors, 5 torso priors, the scale tie, the ratios, the symmetry
    assert len(without) == 1 + 3 + 5 + 1 + len(ratios) + 1 and len(with_torso) == len(without) + 1
    values = gtsam.Values()
    for k in range(N_KEYPOINTS):
        values.insert(builders.keypoint_key(k, 0, 0), L[k])
    values.insert(keys.scale(0), np.array([torso_length(L)]))
    assert all(np.isfinite(f.error(values)) for f in with_torso)
    off = ShapeConfig(symmetry_sigma_rad=0.0, symmetry_sigma_m=0.0)
    assert len(builders.body_priors(off, ratios, L, 0, 0, 0.05, torso_prior=False)) == len(without) - 1


def test_a_new_epoch_walks_from_the_last_for_each_torso_keypoint():
    cfg = ShapeConfig()
    links = builders.epoch_link_factors(cfg, 2, 3, 4.0, mean_shape())
    walks = [f for f in links if isinstance(f, gtsam.BetweenFactorPoint3)]
    assert {tuple(f.keys()) for f in walks} == {(keys.landmark(2, k), keys.landmark(3, k)) for k in range(1, 6)}
    np.testing.assert_allclose(walks[0].noiseModel().sigmas(), cfg.torso_drift_m_per_sqrt_s * 2.0 + 1e-6)


def test_the_motion_prior_takes_the_cameras_own_motion_out():
    cfg = MotionConfig(motion_model="random_walk")
    X = gtsam.Pose3(gtsam.Rot3(), np.array([0.0, 0.0, -2.5]))
    D = gtsam.Pose3(gtsam.Rot3.Ry(0.05), np.array([0.02, 0.0, 0.0]))
    still = builders.motion_factor(cfg, FrameRef(0, 0.0), FrameRef(1, 0.1), X)
    moved = builders.motion_factor(cfg, FrameRef(0, 0.0), FrameRef(1, 0.1), X, motions=(None, CameraStep(D, np.eye(6) * 1e-6)))
    values = gtsam.Values()
    values.insert(keys.pose(0), X)
    values.insert(keys.pose(1), X.compose(D))  # a diver at rest seen from a camera that moved by D
    assert moved.error(values) < 1e-9 < still.error(values)


def test_constant_velocity_is_a_second_difference_once_two_intervals_are_known():
    cfg = MotionConfig()
    X = gtsam.Pose3(gtsam.Rot3(), np.array([0.0, 0.0, -2.5]))
    first = builders.motion_factor(cfg, FrameRef(0, 0.0), FrameRef(1, 0.1), X)
    later = builders.motion_factor(cfg, FrameRef(1, 0.1), FrameRef(2, 0.2), X, FrameRef(0, 0.0), (X, X, X))
    assert isinstance(first, gtsam.BetweenFactorPose3) and set(later.keys()) == {keys.pose(i) for i in range(3)}
    step = gtsam.Pose3(gtsam.Rot3.Rz(0.01), np.array([0.01, 0.0, 0.0]))
    values = gtsam.Values()
    for i in range(3):  # a constant twist: no change of velocity, no cost
        values.insert(keys.pose(i), X.compose(gtsam.Pose3.Expmap(gtsam.Pose3.Logmap(step) * i)))
    assert later.error(values) < 1e-6
    values.update(keys.pose(2), values.atPose3(keys.pose(1)))  # it stops dead
    assert later.error(values) > 1.0
