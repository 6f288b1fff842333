"""The factor-graph tracker: accuracy, occlusions, statuses, bad frames, swaps, batch smoothing.

Assumptions: scenarios at 15 Hz through the 640x480 example rig; ground truth is the published
body frame of the true keypoints; the tracker is told the simulated detector noise.
"""

import dataclasses

import numpy as np
import pytest

from f2f_track import KEYPOINTS, Tracker, per_frame_setpoint
from f2f_track.anthropometry import mean_shape, torso_length
from f2f_track.app.evaluation import run_method
from f2f_track.geometry.body import body_frame, invert_transform, transform_points
from f2f_track.io import load_rig
from f2f_track.metrics import rotation_error_deg, summed_setpoint_error_px
from f2f_track.sim.detector import DetectorModel
from f2f_track.sim.scenarios import SCENARIOS, BoxOccluder, Hide, ScenarioSpec, make_scenario, sample_shape
from f2f_track.tracker import TrackerConfig, pose_adjoint

CLEAN = DetectorModel(sigma_px=1.0, outlier_rate=0, swap_rate=0, dropout_rate=0, side_on_cos=0, away_cos=2)
SHORT = dataclasses.replace(SCENARIOS["station_keeping"], duration_s=8.0)


def _run(tracker, sc, j0=0, j1=None, edit=None):
    out = []
    for j in range(j0, len(sc.t_s) if j1 is None else j1):
        left, right = sc.left[j].copy(), sc.right[j].copy()
        if edit is not None:
            edit(sc.t_s[j], left, right)
        out.append(tracker.update(sc.t_s[j], left, right))
    return out


def _errors(estimates, sc, standoff_m=2.0):
    truth = sc.true_setpoint_px(standoff_m)
    return np.array([summed_setpoint_error_px(e.setpoint_px, truth[j]) if e is not None else np.nan
                     for j, e in enumerate(estimates)])  # fmt: skip


@pytest.fixture(scope="module")
def clean_scenario(request):

    from ..conftest import CALIB

    return make_scenario(SHORT, load_rig(CALIB / "paper_640x480.yaml"), CLEAN, seed=4)


def test_tracks_a_clean_scenario_closely(paper_rig, clean_scenario):
    sc = clean_scenario
    est = _run(Tracker(paper_rig, sigma_px=1.0), sc)
    late = sc.t_s > 3.0
    err = _errors(est, sc)
    assert np.nanmedian(err[late]) < 5.0
    rot = [rotation_error_deg(e.body2cam[:3, :3], sc.body2cam[j, :3, :3]) for j, e in enumerate(est) if late[j]]
    per_frame = [rotation_error_deg(p.body2cam[:3, :3], sc.body2cam[j, :3, :3]) for j in np.flatnonzero(late)
                 if (p := per_frame_setpoint(paper_rig, sc.left[j], sc.right[j])) is not None]  # fmt: skip
    # the torso twists by up to 2.9 deg and the head nods, which the slowly changing shape smooths over
    assert np.median(rot) < 4.0 and np.median(rot) < 0.5 * np.median(per_frame)
    assert all(e.status == "tracking" for e, ok in zip(est, late, strict=True) if ok)
    last = est[-1]
    np.testing.assert_allclose(last.features_px, paper_rig.left.project(sc.P_cam[-1]), atol=3.0)
    np.testing.assert_allclose(last.depth_m, sc.P_cam[-1][:, 2], atol=0.05)


def test_beats_the_per_frame_method_under_noise(paper_rig):
    sc = make_scenario(SHORT, paper_rig, DetectorModel(sigma_px=10.0), seed=7)
    est = _run(Tracker(paper_rig, sigma_px=10.0), sc)
    truth = sc.true_setpoint_px(2.0)
    ours = _errors(est, sc)[sc.t_s > 1]
    theirs = [summed_setpoint_error_px(p.setpoint_px, truth[j]) for j in range(len(sc.t_s))
              if sc.t_s[j] > 1 and (p := per_frame_setpoint(paper_rig, sc.left[j], sc.right[j])) is not None]  # fmt: skip
    assert np.isfinite(ours).all()
    assert np.median(ours) * 10 < np.median(theirs)


def test_keeps_a_divers_own_scale(paper_rig):
    """A diver 10 % larger than the average is not pulled toward the average."""
    shape = sample_shape(np.random.default_rng(0), "male")
    big = shape * 1.1 * torso_length(shape) ** -1 * 0.52  # torso 10 % above the pooled mean 0.52 m
    sc = make_scenario(SHORT, paper_rig, DetectorModel(sigma_px=2.0), seed=8, shape=big)
    est = _run(Tracker(paper_rig, sigma_px=2.0), sc)
    assert torso_length(est[-1].shape_body) == pytest.approx(torso_length(big), rel=0.03)


def test_one_keypoint_hidden_in_one_view(paper_rig, clean_scenario):
    sc = clean_scenario

    def hide(t, left, right):
        if 3.0 <= t < 6.0:
            right[2] = np.nan

    est = _run(Tracker(paper_rig, sigma_px=1.0), sc, edit=hide)
    during = (sc.t_s >= 3.0) & (sc.t_s < 6.0)
    assert all(est[j].status == "tracking" for j in np.flatnonzero(during))
    assert np.nanmax(_errors(est, sc)[during]) < 10.0
    j = np.flatnonzero(during)[-1]
    assert per_frame_setpoint(paper_rig, sc.left[j], np.where(np.arange(6)[:, None] == 2, np.nan, sc.right[j])) is None


def test_coasting_lost_and_reacquired_with_the_shape_kept(paper_rig):
    spec = dataclasses.replace(SCENARIOS["station_keeping"], duration_s=12.0)
    sc = make_scenario(spec, paper_rig, CLEAN, seed=5)

    def blackout(t, left, right):
        if 4.0 <= t < 9.0:
            left[:], right[:] = np.nan, np.nan

    tracker = Tracker(paper_rig, sigma_px=1.0, lost_after_s=2.0)
    est = _run(tracker, sc, edit=blackout)
    status = {round(t, 4): (e.status if e else None) for t, e in zip(sc.t_s, est, strict=True)}
    t = sc.t_s
    assert status[round(t[t >= 4.0][0], 4)] == "coasting"
    assert {status[round(x, 4)] for x in t[(t >= 6.2) & (t < 9.0)]} == {"lost"}
    shape_before = est[np.flatnonzero(t < 4.0)[-1]].shape_body
    back = np.flatnonzero((t >= 9.0) & np.array([s in ("initializing", "tracking") for s in status.values()]))
    assert t[back[0]] - 9.0 < 1.0  # re-acquired within a second
    assert status[round(t[-1], 4)] == "tracking"
    np.testing.assert_allclose(est[back[0]].shape_body, shape_before, atol=0.02)
    assert tracker.stats["lost"] == 1 and tracker.stats["initializations"] == 2


def test_bad_frames_are_rejected_and_tracking_continues(paper_rig, clean_scenario):
    sc = clean_scenario
    tracker = Tracker(paper_rig, sigma_px=1.0)
    _run(tracker, sc, 0, 40)
    t = sc.t_s[40]
    bad = sc.left[40].copy()
    bad[1, 0] = np.inf
    assert tracker.update(t, bad, sc.right[40]) is None
    lik = sc.left[40].copy()
    lik[2, 2] = 1.3
    assert tracker.update(t, lik, sc.right[40]) is None
    assert tracker.update(t, sc.left[40][:5], sc.right[40]) is None
    assert tracker.update(float("nan"), sc.left[40], sc.right[40]) is None
    assert tracker.update(t, sc.left[40], sc.right[40]) is not None
    assert tracker.update(t, sc.left[41], sc.right[41]) is None  # repeated timestamp
    assert tracker.update(sc.t_s[39], sc.left[41], sc.right[41]) is None  # backwards
    outside = sc.left[41].copy()
    outside[3, 0] = 900.0  # beyond the 640 px image: that keypoint is not used, the frame is
    assert tracker.update(sc.t_s[41], outside, sc.right[41]).status == "tracking"
    assert tracker.stats["outside_image"] == 1
    est = _run(tracker, sc, 42, 60)
    assert all(e.status == "tracking" and np.isfinite(e.setpoint_px).all() for e in est)
    assert tracker.gate.rejected == {"bad detections": 3, "timestamp not finite": 1, "timestamp too close": 1,
                                     "timestamp jump": 1}  # fmt: skip
    assert np.nanmax(_errors([None] * 42 + est, sc)[42:60]) < 10.0


def test_label_swaps_are_detected_and_corrected(paper_rig, clean_scenario):
    sc = clean_scenario
    swapped_at = set(range(60, 120, 7))

    def swap(t, left, right):
        j = int(np.searchsorted(sc.t_s, t))
        if j in swapped_at:
            left[[2, 3]] = left[[3, 2]]

    tracker = Tracker(paper_rig, sigma_px=1.0)
    est = _run(tracker, sc, edit=swap)
    flagged = {j for j, e in enumerate(est) if e is not None and "swap:left:shoulders" in e.flags}
    assert flagged == swapped_at and tracker.stats["swaps"] == len(swapped_at)
    assert np.nanmax(_errors(est, sc)[60:120]) < 10.0


def test_outliers_are_flagged(paper_rig, clean_scenario):
    sc = clean_scenario

    def jump(t, left, right):
        if abs(t - sc.t_s[80]) < 1e-9:
            right[0, :2] += (150.0, -90.0)

    est = _run(Tracker(paper_rig, sigma_px=1.0), sc, edit=jump)
    assert "outlier:right:nose_bridge" in est[80].flags
    assert _errors(est, sc)[80] < 10.0


def test_covariance_is_a_shrinking_covariance(paper_rig, clean_scenario):
    est = _run(Tracker(paper_rig, sigma_px=1.0), clean_scenario)
    first, last = next(e for e in est if e is not None).covariance, est[-1].covariance
    for C in (first, last):
        np.testing.assert_allclose(C, C.T, atol=1e-12)
        assert np.linalg.eigvalsh(C).min() > 0
    assert np.trace(last[3:, 3:]) < np.trace(first[3:, 3:])


def test_batch_smoothing_matches_the_frames(paper_rig, clean_scenario):
    sc = clean_scenario
    tracker = Tracker(paper_rig, sigma_px=1.0, keep_history=True)
    causal = _run(tracker, sc)
    batch = tracker.smooth()
    # the batch also covers the frames buffered for initialisation, which had no causal estimate
    assert {c.t_s for c in causal if c is not None} < {b.t_s for b in batch}
    index = {t: j for j, t in enumerate(sc.t_s)}
    truth = sc.true_setpoint_px(2.0)
    err = [summed_setpoint_error_px(b.setpoint_px, truth[index[b.t_s]]) for b in batch if b.t_s > 3]
    assert np.median(err) < 5.0
    with pytest.raises(ValueError, match="keep_history"):
        Tracker(paper_rig).smooth()


def test_smoothing_until_a_time_uses_nothing_later(paper_rig, clean_scenario):
    """``smooth(until_t_s=t)`` is the same whether the log goes on after t or not, differs from
    the whole log's solution, and is the whole solution when t is the last frame."""
    sc = clean_scenario
    t_cut = 4.0
    whole, short = (Tracker(paper_rig, sigma_px=1.0, keep_history=True) for _ in range(2))
    _run(whole, sc)
    _run(short, sc, j1=int(np.searchsorted(sc.t_s, t_cut + 1.0)))  # a second more than asked for
    tight = dict(max_iterations=200, relative_tol=1e-12)
    a, b = whole.smooth(until_t_s=t_cut, **tight), short.smooth(until_t_s=t_cut, **tight)
    assert [e.t_s for e in a] == [e.t_s for e in b] and max(e.t_s for e in a) <= t_cut
    assert max(np.abs(x.setpoint_px - y.setpoint_px).max() for x, y in zip(a, b, strict=True)) < 1e-3
    full = {e.t_s: e for e in whole.smooth(**tight)}
    assert max(np.abs(x.setpoint_px - full[x.t_s].setpoint_px).max() for x in a) > 0.01  # later frames do count
    end = whole.smooth(until_t_s=sc.t_s[-1], **tight)
    assert max(np.abs(x.setpoint_px - full[x.t_s].setpoint_px).max() for x in end) < 1e-9


def test_random_walk_motion_model_runs(paper_rig, clean_scenario):
    est = _run(Tracker(paper_rig, sigma_px=1.0, motion_model="random_walk"), clean_scenario)
    assert np.nanmedian(_errors(est, clean_scenario)[clean_scenario.t_s > 3]) < 10.0


def test_ibvs_from_the_tracker(paper_rig, clean_scenario):
    tracker = Tracker(paper_rig, sigma_px=1.0, ibvs_dof=(True, True, True, False, True, False))
    est = _run(tracker, clean_scenario)[-1]
    cmd = tracker.ibvs(est)
    assert cmd.twist[3] == 0 and cmd.twist[5] == 0 and cmd.twist[2] > 0  # diver at ~2.5 m, standoff 2 m


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [({"standoff_m": -1.0}, "standoff_m"), ({"lag_s": 0.0}, "lag_s"), ({"robust_kernel": "tukey"}, "robust_kernel"),
     ({"motion_model": "spline"}, "motion_model"), ({"min_init_points": 2}, "min_init_points")],
)  # fmt: skip
def test_config_is_checked(kwargs, match):
    with pytest.raises(ValueError, match=match):
        TrackerConfig.create(**kwargs)
    with pytest.raises(TypeError, match="lag"):
        TrackerConfig.create(lag=2.0)


def test_pose_adjoint_is_gtsams(rng):
    import gtsam

    for _ in range(5):
        T = gtsam.Pose3.Expmap(rng.normal(size=6)).matrix()
        np.testing.assert_allclose(pose_adjoint(T), gtsam.Pose3(T).AdjointMap(), atol=1e-12)


def test_one_configuration_serves_every_resolution(paper_rig):
    """The same dive seen by the rig at 640x480 and at 1600x1200 (every pixel figure 2.5x): with
    the detector's noise given in each rig's pixels, the errors scale by 2.5 and nothing else
    changes (the gates are angles). With the gates in fixed pixels, the 1600 px rig dropped good
    detections as outliers."""
    big = paper_rig.scaled(2.5)
    detector = DetectorModel(sigma_px=10.0)
    medians = []
    for rig in (paper_rig, big):
        sc = make_scenario(SHORT, rig, detector, seed=3)
        tracker = Tracker(rig, sigma_px=detector.sigma_at(rig.size[0]))
        est = _run(tracker, sc)
        medians.append(np.nanmedian(_errors(est, sc)[sc.t_s > 1.0]) / (rig.size[0] / 640))
        assert tracker.stats["outliers"] < 0.05 * 6 * len(sc.t_s) * 2  # the 4 % outliers, not more
    assert medians[1] == pytest.approx(medians[0], rel=0.1)


def test_epoch_timestamps_give_the_same_track(paper_rig, clean_scenario):
    """ROS stamps count seconds since 1970: the blocks of the smoother, the motion prior and the
    gates see only differences, so the track is the same to float rounding."""
    sc = clean_scenario
    runs = []
    for offset in (0.0, 1.7e9):
        tracker = Tracker(paper_rig, sigma_px=1.0)
        runs.append([tracker.update(t + offset, sc.left[j], sc.right[j]) for j, t in enumerate(sc.t_s)])
    assert [e is None for e in runs[0]] == [e is None for e in runs[1]]
    diff = max(np.abs(a.setpoint_px - b.setpoint_px).max() for a, b in zip(*runs, strict=True) if a is not None)
    assert diff < 1e-3


def test_a_mirror_flip_the_frames_do_not_back_is_refused(paper_rig, monkeypatch):
    """A template that scores every frame for the mirror (as the survey's shape did for real
    bodies' own proportions) makes the tracker try the flip; the recent frames, solved afresh,
    fit the true turn better (or have no other), so the track goes on in the true turn."""
    import f2f_track.tracker.readout as readout

    spec = dataclasses.replace(SCENARIOS["station_keeping"], duration_s=8.0, yaw=lambda t: 0.6 + 0.0 * t)
    sc = make_scenario(spec, paper_rig, DetectorModel(sigma_px=2.0), seed=1)  # turned 34 degrees
    monkeypatch.setattr(readout, "mirror_evidence", lambda *args: -10.0)
    tracker = Tracker(paper_rig, sigma_px=2.0)
    est = _run(tracker, sc)
    assert tracker.stats["mirror_flips_refused"] >= 10 and tracker.stats["initializations"] <= 2
    rot = np.array([rotation_error_deg(e.body2cam[:3, :3], sc.body2cam[j][:3, :3])
                    for j, e in enumerate(est) if e is not None and sc.t_s[j] > 1.0])  # fmt: skip
    assert rot.max() < 30.0 and np.median(rot) < 10.0  # never turned into the mirror (68 degrees off)


def test_a_mirror_flip_waits_for_a_frame_it_can_compare_on(paper_rig, monkeypatch):
    """From 3 s on, every other frame triangulates too few keypoints to be kept (three hidden in
    the right view) and the template backs the mirror: a flip called on such a frame waits for
    the next kept one and is compared there (and refused, as above), instead of restarting the
    track blind (re-initialised from nothing, 'lost' while its frames gather)."""
    import itertools

    import f2f_track.tracker.readout as readout

    spec = dataclasses.replace(SCENARIOS["station_keeping"], duration_s=8.0, yaw=lambda t: 0.6 + 0.0 * t)
    sc = make_scenario(spec, paper_rig, DetectorModel(sigma_px=2.0), seed=1)
    right = sc.right.copy()
    late = np.flatnonzero(sc.t_s >= 3.0)
    right[late[1::2], 3:] = np.nan  # the right shoulder and both hips on every other frame
    scored = itertools.count()  # the evidence is scored every third frame: the first 10 after ~2 s
    monkeypatch.setattr(readout, "mirror_evidence", lambda *args: -10.0 if next(scored) >= 10 else 0.0)
    tracker = Tracker(paper_rig, sigma_px=2.0)
    est = [tracker.update(t, sc.left[j], right[j]) for j, t in enumerate(sc.t_s)]
    assert tracker.stats["mirror_flips"] == 0 and tracker.stats["initializations"] == 1  # no blind restart
    assert tracker.stats["mirror_flips_refused"] >= 5
    assert all(e is not None and e.status != "lost" for j, e in enumerate(est) if sc.t_s[j] > 1.0)


def test_odd_clocks_never_drop_or_block_the_track(paper_rig, clean_scenario):
    """A frame repeated 0.5 ms later, one timestamp a million seconds ahead, numbers too large for
    a float: each is skipped and counted; the track goes on (no frame without an estimate, no
    later frame blocked, no OverflowError)."""
    sc = clean_scenario
    tracker = Tracker(paper_rig, sigma_px=1.0)
    out, missing = [], []
    for j in range(len(sc.t_s)):
        est = tracker.update(sc.t_s[j], sc.left[j], sc.right[j])
        out.append(est)
        if j in (40, 60):
            assert tracker.update(sc.t_s[j] + 0.0005, sc.left[j], sc.right[j]) is None
        if j == 50:
            assert tracker.update(sc.t_s[j] + 1e6, sc.left[j], sc.right[j]) is None
            assert tracker.update(10**400, sc.left[j], sc.right[j]) is None
            assert tracker.update(1e308, sc.left[j], sc.right[j]) is None
        if j > 30 and (est is None or est.status != "tracking"):
            missing.append(j)
    assert missing == []
    assert tracker.gate.rejected == {"timestamp too close": 2, "timestamp jump": 1, "timestamp not finite": 1,
                                     "timestamp out of range": 1}  # fmt: skip
    assert tracker.stats["initializations"] == 1 and tracker.stats["clock_restarts"] == 0


def test_a_confirmed_clock_jump_restarts_the_track(paper_rig, clean_scenario):
    sc = clean_scenario
    tracker = Tracker(paper_rig, sigma_px=1.0)
    n = len(sc.t_s)
    for j in range(n):
        t = sc.t_s[j] + (1000.0 if j >= n // 2 else 0.0)  # the recording resumes 1000 s later
        est = tracker.update(t, sc.left[j], sc.right[j])
    assert tracker.stats["clock_restarts"] == 1 and tracker.stats["initializations"] == 2
    assert est is not None and est.status == "tracking"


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


def _stress_run(paper_rig, spec, seed):
    sc = make_scenario(spec, paper_rig, DETECTOR, seed=seed)
    return sc, run_method("tracker", sc, 2.0, 2.0), run_method("per-frame", sc, 2.0, 2.0)


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("name", STRESS)
def test_tracker_rides_out_the_occlusion(paper_rig, name, seed):
    spec, (t0, t1) = STRESS[name]
    sc, tracker, per_frame = _stress_run(paper_rig, spec, seed)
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
    sc, tracker, _ = _stress_run(paper_rig, spec, seed)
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
