"""One track's state and per-frame steps: the prediction, the stamps, the recent frames, and the
motion prior that follows the data (``adapt_accel_max``, off by default): it leaves a slow dive
exactly as it was and loosens for a real body's motion, where the fixed prior lets the torso
stretch along the line of sight (docs/experiments.md).

Assumptions: poses ``camL2model``; twists rotation first, per second (GTSAM's Pose3 tangent).
"""

import dataclasses

import gtsam
import numpy as np
import pytest

from f2f_track import Tracker
from f2f_track.anthropometry import mean_shape, torso_length
from f2f_track.gate import Frame
from f2f_track.graph import keys
from f2f_track.sim.detector import DetectorModel
from f2f_track.sim.scenarios import SCENARIOS, make_scenario
from f2f_track.tracker.config import MotionConfig, TrackerConfig
from f2f_track.tracker.mirror import MirrorTest
from f2f_track.tracker.state import CameraStep, FrameRef, KeptFrame
from f2f_track.tracker.track import Track, new_smoother

from ..conftest import SHARED_DATA

MOCAP = SHARED_DATA / "mocap"


def _run(rig, sc, **config):
    sigma_px = DetectorModel(sigma_px=2.0).sigma_at(rig.size[0])  # the 2 px of 640 px on this rig
    tracker = Tracker(rig, config=TrackerConfig.create(sigma_px=sigma_px, **config))
    out = [tracker.update(t, left, right) for t, left, right in zip(sc.t_s, sc.left, sc.right, strict=True)]
    return tracker, out


def test_a_slow_dive_is_left_exactly_as_it_was(paper_rig):
    spec = dataclasses.replace(SCENARIOS["station_keeping"], duration_s=8.0)
    sc = make_scenario(spec, paper_rig, DetectorModel(sigma_px=2.0), seed=1)
    fixed, a = _run(paper_rig, sc)
    adaptive, b = _run(paper_rig, sc, adapt_accel_max=4.0)
    assert adaptive.track.accel_scale == 1.0
    for x, y in zip(a, b, strict=True):
        assert (x is None) == (y is None)
        if x is not None:
            assert np.array_equal(x.setpoint_px, y.setpoint_px, equal_nan=True)


def test_a_bad_adaptation_bound_is_refused():
    for bad in (0.5, float("nan"), 0.0):
        with pytest.raises(ValueError, match="adapt_accel_max"):
            MotionConfig(adapt_accel_max=bad)


@pytest.mark.skipif(not MOCAP.is_dir(), reason="../shared/data/mocap is not present")
def test_a_real_bodys_motion_loosens_the_prior_and_holds_the_torso(paper_rig):
    from f2f_track.io.bvh import read_bvh
    from f2f_track.sim.mocap import mocap_scenario, take_keypoints

    take = take_keypoints(read_bvh(MOCAP / "cmu_01_14.bvh"))
    sc = mocap_scenario(take, paper_rig, "prone_facing", DetectorModel(sigma_px=2.0), 1, 20.0)
    truth = torso_length(sc.shape_body.mean(axis=0))
    _, a = _run(paper_rig, sc)
    adaptive, b = _run(paper_rig, sc, adapt_accel_max=4.0)
    assert adaptive.track.accel_scale > 1.5
    err = [abs(torso_length(next(e for e in reversed(est) if e is not None).shape_body) / truth - 1) for est in (a, b)]
    assert err[1] < 0.5 * err[0]  # the fixed prior's torso ends ~70 % long here, the adaptive one's far less


def _track_of(pose: gtsam.Pose3, velocity: np.ndarray) -> Track:
    cfg = TrackerConfig()
    track = Track(new_smoother(cfg), MirrorTest(cfg.mirror), pose, mean_shape(), epoch=3, epoch_t=0.0, init_t=0.0,
                  last_measured_t=1.0, last=FrameRef(10, 1.0))  # fmt: skip
    track.velocity = velocity
    return track


def test_the_prediction_moves_the_last_pose_by_the_velocity_and_then_by_the_cameras_motion():
    X = gtsam.Pose3(gtsam.Rot3.Ry(0.3), np.array([0.1, 0.0, -2.5]))
    twist = np.array([0.0, 0.2, 0.0, 0.05, 0.0, 0.0])  # rotation first, per second
    track = _track_of(X, twist)
    expected = X.compose(gtsam.Pose3.Expmap(twist * 0.5))
    assert track.predict(1.5, None).equals(expected, 1e-12)
    D = gtsam.Pose3(gtsam.Rot3.Rz(0.02), np.array([0.01, 0.0, 0.0]))
    assert track.predict(1.5, CameraStep(D, np.eye(6))).equals(expected.compose(D), 1e-12)
    assert track.pose.equals(X, 0.0)  # a query: the track is as it was


def test_a_frames_stamps_are_its_own_and_the_epochs_renewed():
    track = _track_of(gtsam.Pose3(), np.zeros(6))
    stamps = track.stamps([FrameRef(11, 1.1)], 1.1)
    assert stamps == {keys.pose(11): 1.1, keys.head(11): 1.1, **{keys.landmark(3, k): 1.1 for k in range(1, 6)}}


def test_the_recent_frames_are_the_usable_ones_of_the_last_window():
    track = _track_of(gtsam.Pose3(), np.zeros(6))
    for j, usable in enumerate([True, True, True, False, True]):
        track.remember(KeptFrame(Frame(j * 0.25, None, None), None, None), usable, window_s=0.5)
    assert [k.frame.t_s for k in track.recent] == [0.5, 1.0]  # 0.5 apart is still within; 0.75 was not usable
