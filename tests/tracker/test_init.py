"""(Re)initialisation: candidate poses of a window, the window solved in batch, a track started
from it; a mirror flip's candidate that must not be the rejected turn.

Assumptions: the 640x480 example rig; the survey's mean shape as the diver, 2.5 m away, turned
40 degrees about its vertical axis; noise-free detections unless said; 15 Hz.
"""

import numpy as np
import pytest

from f2f_track.anthropometry import mean_shape, ratio_priors
from f2f_track.gate import Frame
from f2f_track.geometry.body import body_frame, invert_transform, transform_points
from f2f_track.geometry.stereo import triangulate
from f2f_track.metrics import rotation_error_deg
from f2f_track.sim.frames import add_pixel_noise, project_stereo
from f2f_track.sim.poses import axis_rotation, canonical_body2cam
from f2f_track.tracker.config import TrackerConfig
from f2f_track.tracker.geometry import PixelNoise, RectifiedGeometry
from f2f_track.tracker.init import candidate_poses, start_track
from f2f_track.tracker.state import KeptFrame, KeyCounter, TrackModel


def _truth():
    body2cam = canonical_body2cam("upright_facing", 2.5)
    body2cam[:3, :3] = body2cam[:3, :3] @ axis_rotation(1, np.radians(40.0))
    return body2cam


def _window(rig, n=8, sigma_px=0.0, seed=0):
    rng = np.random.default_rng(seed)
    P = transform_points(_truth(), mean_shape())
    out = []
    for j in range(n):
        left, right = project_stereo(rig, P)
        if sigma_px:
            left, right = add_pixel_noise(left, rng, sigma_px), add_pixel_noise(right, rng, sigma_px)
        out.append(KeptFrame(Frame(j / 15.0, left, right), triangulate(rig, left, right), None))
    return out


def _model(rig, **overrides):
    cfg = TrackerConfig.create(**overrides)
    geo = RectifiedGeometry(rig)
    return TrackModel(cfg, rig, geo, PixelNoise(cfg.noise, geo.px_scale), ratio_priors(cfg.shape.anthropometry_group),
                      mean_shape(cfg.shape.anthropometry_group))  # fmt: skip


def test_one_candidate_pose_is_the_true_one_for_noise_free_frames(paper_rig):
    template = mean_shape()
    candidates = candidate_poses(paper_rig, _window(paper_rig), template)
    assert len(candidates) >= 2  # the rigid alignment and the PnP solutions
    errors = [np.abs(invert_transform(c.matrix()) - _truth()).max() for c in candidates]
    assert min(errors) < 1e-6  # camL2model inverted is body2cam when the model frame is the body's


def test_a_window_without_keypoints_has_no_candidate(paper_rig):
    window = _window(paper_rig, n=3)
    empty = [k._replace(points=triangulate(paper_rig, np.full((6, 3), np.nan), np.full((6, 3), np.nan)))
             for k in window]  # fmt: skip
    assert candidate_poses(paper_rig, empty, mean_shape()) == []
    with pytest.raises(RuntimeError, match="no initial pose"):
        start_track(_model(paper_rig), KeyCounter(), empty, mean_shape(), False)


def test_a_started_track_holds_the_windows_solution(paper_rig):
    keys = KeyCounter()
    window = _window(paper_rig)  # noise-free, the survey's own shape: nothing for a prior to pull
    started = start_track(_model(paper_rig, sigma_px=1.0), keys, window, mean_shape(), False)
    track = started.track
    body2cam = invert_transform(track.pose.matrix()) @ body_frame(track.landmarks)
    assert rotation_error_deg(body2cam[:3, :3], _truth()[:3, :3]) < 0.5
    assert np.linalg.norm(body2cam[:3, 3] - _truth()[:3, 3]) < 0.01
    assert [f.i for f in started.frames] == list(range(len(window))) and keys.frames == len(window)
    assert track.last == started.frames[-1] and track.prev == started.frames[-2]
    assert track.init_t == track.last_measured_t == window[-1].frame.t_s and started.best
    assert started.n_stereo == 6 * len(window) and started.n_mono == 0
    np.testing.assert_allclose(track.velocity, 0.0, atol=0.05)  # a still diver


def _turn(started):
    return (invert_transform(started.track.pose.matrix()) @ body_frame(started.track.landmarks))[:3, :3]


def test_a_flip_candidate_that_avoids_the_true_turn_is_not_the_best(paper_rig):
    """Avoiding the turn the frames back, the candidate cannot be the best solution: a flip on
    it is discarded."""
    window = _window(paper_rig, sigma_px=1.0)
    started = start_track(_model(paper_rig, sigma_px=1.0), KeyCounter(), window, mean_shape(), False,
                          avoid_R_body2cam=_truth()[:3, :3])  # fmt: skip
    assert not started.best


def test_a_flip_candidate_that_avoids_the_mirror_takes_the_true_turn(paper_rig):
    from f2f_track.tracker.mirror import mirror_rotation

    window = _window(paper_rig, sigma_px=1.0)
    mirrored = mirror_rotation(_truth()[:3, :3], _truth()[:3, 3])
    assert rotation_error_deg(mirrored, _truth()[:3, :3]) > 60.0
    started = start_track(_model(paper_rig, sigma_px=1.0), KeyCounter(), window, mean_shape(), False,
                          avoid_R_body2cam=mirrored)  # fmt: skip
    assert started.best and rotation_error_deg(_turn(started), _truth()[:3, :3]) < 10.0
