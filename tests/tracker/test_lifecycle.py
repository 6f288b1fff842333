"""A track's life: what an acquisition keeps, when it is ready, the statuses, loss, the flip window.

Assumptions: the 640x480 example rig; a still diver 2.5 m away seen without noise; times in s.
"""

import numpy as np

from f2f_track.anthropometry import mean_shape
from f2f_track.gate import Frame
from f2f_track.geometry.body import transform_points
from f2f_track.geometry.stereo import triangulate
from f2f_track.motion import CameraMotion
from f2f_track.sim.frames import project_stereo
from f2f_track.sim.poses import canonical_body2cam
from f2f_track.tracker.config import LifecycleConfig
from f2f_track.tracker.lifecycle import Acquisition, flip_ready, flip_window, is_lost, measured_status
from f2f_track.tracker.state import CameraStep, KeptFrame

CFG = LifecycleConfig()


def _frame(rig, t_s, hide=0):
    left, right = project_stereo(rig, transform_points(canonical_body2cam("upright_facing", 2.5), mean_shape()))
    left[:hide] = np.nan  # fewer keypoints triangulate
    return Frame(t_s, left, right), triangulate(rig, left, right)


def _shift(dx_m):
    T = np.eye(4)
    T[0, 3] = dx_m
    return CameraMotion(T, np.eye(6) * 1e-4)


def test_an_acquisition_keeps_usable_frames_and_is_ready_once_the_window_is_covered(paper_rig):
    acq = Acquisition()
    dt = CFG.init_window_s / 4
    for n in range(4):
        acq.add(*_frame(paper_rig, n * dt), None, CFG)
    assert len(acq.frames) == 4 and not acq.ready(3 * dt, CFG)  # 3/4 of the window
    acq.add(*_frame(paper_rig, 4 * dt, hide=6 - CFG.min_init_points + 1), None, CFG)  # too few keypoints
    assert len(acq.frames) == 4 and acq.ready(4 * dt, CFG)  # covered, though this frame was not kept


def test_an_acquisition_forgets_frames_older_than_two_windows(paper_rig):
    acq = Acquisition()
    for t in (0.0, 0.1, 2 * CFG.init_window_s + 0.05):
        acq.add(*_frame(paper_rig, t), None, CFG)
    assert [k.frame.t_s for k in acq.frames] == [0.1, 2 * CFG.init_window_s + 0.05]


def test_a_kept_frames_motion_is_composed_since_the_kept_frame_before_and_unknown_at_the_start(paper_rig):
    acq = Acquisition()
    acq.add(*_frame(paper_rig, 0.0), _shift(0.01), CFG)  # the first: nothing before it is known
    acq.add(*_frame(paper_rig, 0.1, hide=6), _shift(0.02), CFG)  # not kept, but the camera moved
    acq.add(*_frame(paper_rig, 0.2), _shift(0.03), CFG)
    acq.add(*_frame(paper_rig, 0.3), None, CFG)  # a call without motion: that interval is unknown
    first, second, third = acq.frames
    assert first.motion is None and third.motion is None
    np.testing.assert_allclose(second.motion.cam2prevcam.translation(), [0.05, 0, 0], atol=1e-12)


def test_the_status_of_a_frame_follows_its_measurements_and_the_tracks_age():
    assert measured_status(5.0, 0, 0.0, CFG) == "coasting"
    assert measured_status(CFG.initializing_s * 0.5, 4, 0.0, CFG) == "initializing"
    assert measured_status(CFG.initializing_s, 4, 0.0, CFG) == "tracking"


def test_a_track_is_lost_lost_after_s_after_its_last_measurements():
    assert not is_lost(10.0 + CFG.lost_after_s * 0.99, 10.0, CFG)
    assert is_lost(10.0 + CFG.lost_after_s, 10.0, CFG)


def test_a_flip_waits_for_a_kept_frame_and_starts_without_the_first_frames_motion(paper_rig):
    recent = [KeptFrame(*_frame(paper_rig, t), CameraStep.of(_shift(0.01))) for t in (0.0, 0.1, 0.2)]
    later = _frame(paper_rig, 0.3)[0]
    assert flip_ready(recent, recent[-1].frame) and not flip_ready(recent, later)
    assert flip_ready(recent[:1], later)  # fewer than two: nothing to wait for
    window = flip_window(recent)
    assert window[0].motion is None and all(w.motion is r.motion for w, r in zip(window[1:], recent[1:], strict=True))
    assert [k.frame for k in window] == [k.frame for k in recent] and recent[0].motion is not None
