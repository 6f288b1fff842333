"""Occlusion stress tests: the tracker keeps a usable estimate while keypoints are hidden.

Assumptions: simulated dives at 15 Hz through the 640x480 example rig with the default detector
model at 2 px (4% outliers, 2% swaps, 3% dropouts, self-occlusion; an occluded keypoint gets a
far-off, low-likelihood guess); two seeds each. Pass/fail, no timings:
- availability (tracking or coasting) >= 99% of the occluded frames;
- the summed setpoint error while occluded stays within 1.5x (+ 5 px) of the same run's error on
  the visible frames before, and under 50 px in every occluded frame;
- the per-frame method, on the same frames, has no estimate in most of them (it is a real stress).
"""

import dataclasses

import numpy as np
import pytest

from f2f_track import KEYPOINTS
from f2f_track.anthropometry import mean_shape
from f2f_track.app.evaluation import run_method
from f2f_track.geometry.body import body_frame, invert_transform, transform_points
from f2f_track.sim.detector import DetectorModel
from f2f_track.sim.scenarios import SCENARIOS, BoxOccluder, Hide, ScenarioSpec, make_scenario

DETECTOR = DetectorModel(sigma_px=2.0)
SEEDS = (0, 1)


def _side_on_yaw(t):
    """Facing, turned side-on (a shoulder and a hip hidden) from 3.5 s to 8.5 s, facing again."""
    return np.interp(t, [0, 2, 3.5, 8.5, 10, 13], [0, 0, np.pi / 2, np.pi / 2, 0, 0])


STRESS = {
    "side_on_5s": (ScenarioSpec(yaw=_side_on_yaw, duration_s=13.0), (3.5, 8.5)),
    "shoulder_hidden_left_view_3s": (
        ScenarioSpec(duration_s=10.0, occluders=(Hide(("left_shoulder",), 4.0, 7.0, ("left",)),)),
        (4.0, 7.0),
    ),
    "box_sweeps_across": (ScenarioSpec(duration_s=14.0, occluders=(BoxOccluder(t0_s=4.0, t1_s=12.0),)), (4.0, 12.0)),
    "turn_360": (dataclasses.replace(SCENARIOS["turning"], duration_s=28.0), (3.0, 27.0)),
}


def _run(paper_rig, spec, seed):
    sc = make_scenario(spec, paper_rig, DETECTOR, seed=seed)
    return sc, run_method("tracker", sc, 2.0, 2.0), run_method("per-frame", sc, 2.0, 2.0)


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("name", STRESS)
def test_tracker_rides_out_the_occlusion(paper_rig, name, seed):
    spec, (t0, t1) = STRESS[name]
    sc, tracker, per_frame = _run(paper_rig, spec, seed)
    during = (sc.t_s >= t0) & (sc.t_s < t1)
    before = (sc.t_s >= 1.0) & (sc.t_s < t0)
    assert np.isin(tracker.status[during], ("tracking", "coasting")).mean() >= 0.99
    err = tracker.setpoint_err_px
    assert np.median(err[during]) <= 1.5 * np.median(err[before]) + 5.0
    assert np.max(err[during]) < 50.0
    assert np.isfinite(per_frame.setpoint_err_px[during]).mean() < 0.5


@pytest.mark.parametrize("seed", SEEDS)
def test_the_turn_is_followed_all_the_way_round(paper_rig, seed):
    spec, (t0, t1) = STRESS["turn_360"]
    sc, tracker, _ = _run(paper_rig, spec, seed)
    during = (sc.t_s >= t0) & (sc.t_s < t1)
    assert np.median(tracker.rot_err_deg[during]) < 10.0
    assert np.percentile(tracker.rot_err_deg[during], 95) < 30.0  # no lasting flip on the way round


@pytest.mark.parametrize("seed", SEEDS)
def test_every_keypoint_gone_for_5s_then_reacquired_with_the_shape_kept(paper_rig, seed):
    gone = Hide(KEYPOINTS, 4.0, 9.0, absent=True)  # the detector reports nothing at all
    # a diver 10 % larger than average, so that keeping the learned shape and restarting from
    # the mean shape differ by centimetres (re-initialising after a 5 s gap moves the shape by
    # ~1 cm: the head nods in the meantime, and the nose takes the body frame with it)
    big = 1.1 * mean_shape()
    sc = make_scenario(ScenarioSpec(duration_s=13.0, occluders=(gone,)), paper_rig, DETECTOR, seed=seed, shape=big)
    m = run_method("tracker", sc, 2.0, 2.0, keep_estimates=True)
    t, status = sc.t_s, m.status
    assert set(status[(t >= 4.0) & (t < 5.8)]) == {"coasting"}  # lost_after_s = 2 after the last measurement
    assert set(status[(t >= 6.2) & (t < 9.0)]) == {"lost"}
    back = np.flatnonzero((t >= 9.0) & np.isin(status, ("initializing", "tracking")))
    assert t[back[0]] - 9.0 < 1.0  # re-acquired within a second
    shape_before = m.estimates[np.flatnonzero(t < 4.0)[-1]].shape_body
    shape_after = m.estimates[back[0]].shape_body
    np.testing.assert_allclose(shape_after, shape_before, atol=0.02)  # the learned shape is kept
    # kept, not restarted from the population's mean shape (which a re-initialisation without
    # the learned shape would start from)
    mean = transform_points(invert_transform(body_frame(mean_shape())), mean_shape())
    assert np.abs(shape_after - shape_before).max() < 0.5 * np.abs(shape_after - mean).max()
    assert np.isin(status[t >= 10.5], ("tracking",)).mean() >= 0.99
