"""The tracker told the camera's own motion: it helps when the camera moves, and a bad motion is
refused, counted and forgotten while tracking goes on.

Assumptions: a static diver 2.5 m ahead, the camera swinging 0.4 rad about a point on the diver
(an orbit, as a servoing robot moves); cam2prevcam maps the current left optical frame into the
previous one; covariance rotation first (docs/conventions.md).
"""

import numpy as np
import pytest

from f2f_track import Tracker
from f2f_track.geometry.body import body_frame, invert_transform, transform_points
from f2f_track.geometry.se3 import exp_twist
from f2f_track.metrics import rotation_error_deg
from f2f_track.sim.detector import DetectorModel, self_occlusion
from f2f_track.sim.frames import project_stereo
from f2f_track.sim.poses import axis_rotation, canonical_body2cam
from f2f_track.sim.scenarios import sample_shape

RATE_HZ = 15.0


def _swinging_camera(t_s: float) -> np.ndarray:
    """cam2world of a camera orbiting 0.4 rad either way about a point 2.5 m ahead, period 6 s."""
    T = np.eye(4)
    T[:3, :3] = axis_rotation(1, 0.4 * np.sin(2 * np.pi * t_s / 6.0))
    T[:3, 3] = np.array([0.0, 0.0, 2.5]) - T[:3, :3] @ np.array([0.0, 0.0, 2.5])
    return T


def _frames(rig, seed: int, sigma_px: float, n: int = 300):
    """(t_s, left, right, cam2world, true body2cam) per frame."""
    rng = np.random.default_rng(seed)
    P_world = transform_points(canonical_body2cam("upright_facing", 2.5), sample_shape(rng))
    det = DetectorModel(sigma_px=sigma_px)
    out = []
    for j in range(n):
        t = j / RATE_HZ
        cam2world = _swinging_camera(t)
        P = transform_points(invert_transform(cam2world), P_world)
        left, right = project_stereo(rig, P)
        truth = body_frame(P)
        visible = self_occlusion(truth, det)
        out.append((t, det.detect(left[:, :2], visible, rng, 640), det.detect(right[:, :2], visible, rng, 640),
                    cam2world, truth))  # fmt: skip
    return out


def _median_rotation_error(rig, frames, with_motion: bool) -> float:
    tracker = Tracker(rig, sigma_px=10.0)
    errors, prev = [], None
    for t, left, right, cam2world, truth in frames:
        motion = None
        if with_motion and prev is not None:
            motion = (invert_transform(prev) @ cam2world, np.eye(6) * 1e-6)
        prev = cam2world
        est = tracker.update(t, left, right, camera_motion=motion)
        if est is not None and t > 2.0:
            errors.append(rotation_error_deg(est.body2cam[:3, :3], truth[:3, :3]))
    assert tracker.stats["camera_motion_rejected"] == 0
    return float(np.median(errors))


@pytest.mark.parametrize("seed", [0, 3])
def test_camera_motion_helps_when_the_camera_swings(paper_rig, seed):
    """At 10 px the swinging camera's motion, unexplained, is taken for the diver's; told, the
    orientation error falls (seeds 0 and 3: 21 -> 6 and 11 -> 7 degrees when written)."""
    frames = _frames(paper_rig, seed, 10.0)
    without = _median_rotation_error(paper_rig, frames, False)
    told = _median_rotation_error(paper_rig, frames, True)
    assert told < 0.8 * without


def test_bad_camera_motions_are_refused_counted_and_tracking_goes_on(paper_rig):
    frames = _frames(paper_rig, 5, 2.0, n=120)
    tracker = Tracker(paper_rig, sigma_px=2.0)
    bad = {40: (np.full((4, 4), np.nan), np.eye(6)), 50: np.diag([1.0, 2.0, 1.0, 1.0]),
           60: exp_twist([10.0, 0, 0, 0, 0, 0]), 70: (np.eye(4), -np.eye(6))}  # fmt: skip
    prev, estimates = None, []
    for j, (t, left, right, cam2world, _) in enumerate(frames):
        motion = None if prev is None else (invert_transform(prev) @ cam2world, np.eye(6) * 1e-6)
        prev = cam2world
        estimates.append(tracker.update(t, left, right, camera_motion=bad.get(j, motion)))
    assert tracker.stats["camera_motion_rejected"] == 4
    assert tracker.stats["camera_motion_used"] == len(frames) - 1 - 4
    after = [e for e in estimates[30:] if e is not None]
    assert len(after) == len(frames) - 30  # no frame lost its estimate
    assert all(e.status in ("tracking", "coasting") for e in after)
    assert all(np.isfinite(e.setpoint_px).all() and np.isfinite(e.body2cam).all() for e in after)


def _step(dx_m: float) -> np.ndarray:
    T = np.eye(4)
    T[0, 3] = dx_m
    return T


def test_the_intake_says_what_it_did_with_each_calls_motion():
    from f2f_track.motion import MotionLimits
    from f2f_track.tracker.camera_motion import CameraMotionInput

    intake = CameraMotionInput(MotionLimits(max_speed_m_per_s=1.0))
    assert intake.add(0.0, None) is None
    assert intake.add(0.1, _step(0.05)) is True
    assert intake.add(0.2, _step(5.0)) is False  # 5 m in 0.1 s: absurd for the limits
    assert intake.add(0.3, np.full((4, 4), np.nan)) is False  # not a rigid transform
    assert intake.take() is None  # unknown: calls without a usable motion in the interval


def test_the_motions_between_used_frames_are_composed_and_a_forgotten_interval_is_unknown():
    from f2f_track.motion import MotionLimits
    from f2f_track.tracker.camera_motion import CameraMotionInput

    intake = CameraMotionInput(MotionLimits())
    intake.add(0.0, _step(0.0))
    intake.take()  # the first used frame
    intake.add(0.1, _step(0.02))
    intake.add(0.2, _step(0.03))  # a frame the gate rejected still moved the camera
    np.testing.assert_allclose(intake.take().cam2prevcam, _step(0.05), atol=1e-12)
    intake.add(0.3, _step(0.01))
    intake.forget()
    assert intake.take() is None
    intake.add(0.4, _step(0.01))
    assert intake.take() is not None  # a new interval after the forgotten one
