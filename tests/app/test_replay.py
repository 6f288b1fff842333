"""Replay evaluation: methods side by side on the same frames; every refused frame counted.

Assumptions: a short simulated log with ground truth through the 640x480 rig; the reference
setpoint is the paper's hand-labelled kind, one (6, 2) array for the whole log.
"""

import dataclasses
import json

import numpy as np
import pytest

from f2f_track.anthropometry import mean_shape
from f2f_track.app.evaluation import evaluate
from f2f_track.app.replay import read_reference, replay, write_outputs
from f2f_track.errors import LogFormatError
from f2f_track.metrics import summed_setpoint_error_px
from f2f_track.sim.detector import DetectorModel
from f2f_track.sim.scenarios import SCENARIOS, make_scenario


@pytest.fixture(scope="module")
def log(paper_rig):
    spec = dataclasses.replace(SCENARIOS["station_keeping"], duration_s=4.0)
    return make_scenario(spec, paper_rig, DetectorModel(sigma_px=5.0), seed=8).to_log()


def test_methods_run_side_by_side_on_the_same_frames(log, paper_rig):
    r = replay(log, paper_rig, sigma_px=5.0)
    assert list(r.summaries) == ["tracker", "tracker (batch)", "kalman", "per-frame"] and r.against == "ground truth"
    assert all(m.t_s.size == len(log) for m in r.metrics.values())
    assert r.summaries["tracker"].err_median_px < r.summaries["per-frame"].err_median_px / 10
    assert r.summaries["tracker"].availability > 0.99
    # the offline solution of the same frames, with every frame's information, is no worse
    assert r.summaries["tracker (batch)"].err_median_px < r.summaries["tracker"].err_median_px
    doc = json.loads(json.dumps(r.to_json()))  # plain JSON: NaN became null
    assert doc["methods"]["per-frame"]["setpoint_err_px"].count(None) == int(
        np.isnan(r.metrics["per-frame"].setpoint_err_px).sum()
    )


def test_against_a_reference_setpoint(log, paper_rig, tmp_path):
    truth_free = dataclasses.replace(log, body2cam=None, shape_body=None)
    bare = replay(truth_free, paper_rig, methods=("tracker",), batch=False)  # neither: what can be known
    assert not bare.scored and np.isnan(bare.metrics["tracker"].setpoint_err_px).all()
    u = bare.unlabelled["tracker"]
    assert u.availability > 0.9 and sum(u.seconds_per_status.values()) == pytest.approx(log.t_s[-1] - 1.0, abs=0.2)
    assert 0 < u.jitter_px_median < 20 and np.isfinite(u.speed_m_per_s_p95) and u.latency_ms_median > 0
    ref = log.true_setpoint_px(paper_rig, 2.0)[0] + 3.0
    np.savetxt(tmp_path / "ref.txt", ref)
    r = replay(truth_free, paper_rig, methods=("tracker",), reference_px=read_reference(tmp_path / "ref.txt"))
    m = r.metrics["tracker"]
    j = len(log) - 1
    assert m.setpoint_err_px[j] == pytest.approx(summed_setpoint_error_px(m.estimates[j].setpoint_px, ref), abs=1e-9)
    assert np.isnan(m.rot_err_deg).all() and r.against == "reference setpoint"


def test_bad_reference_files(tmp_path):
    (tmp_path / "r.txt").write_text("1 2\n3 4\n")
    with pytest.raises(LogFormatError, match="2 setpoint rows, expected 6"):
        read_reference(tmp_path / "r.txt")
    (tmp_path / "r.txt").write_text("1 2\n3 x\n")
    with pytest.raises(LogFormatError, match="line 2: non-numeric"):
        read_reference(tmp_path / "r.txt")


def test_refused_frames_are_counted_not_dropped_silently(log, paper_rig):
    left, t = log.left.copy(), log.t_s.copy()
    left[5, 2, 0] = np.inf  # a corrupt detection
    t[8] = t[7]  # a repeated timestamp: only the filters care about time
    for method, want in (("tracker", 2), ("kalman", 2), ("per-frame", 1)):
        m = evaluate(method, paper_rig, t, left, log.right, log.true_setpoint_px(paper_rig, 2.0), log.body2cam)
        assert m.rejected == want, method
        assert m.status[5] == "none" and np.isnan(m.setpoint_err_px[5])


def test_outputs_are_written(log, paper_rig, tmp_path):
    r = replay(log, paper_rig, methods=("tracker", "per-frame"))
    names = sorted(p.name for p in write_outputs(r, log, paper_rig, tmp_path, plots=False))
    assert names == ["metrics.json", "per-frame.tum", "tracker.tum", "tracker_batch.tum"]


def test_a_log_the_tracker_never_estimates_replays_and_says_so(tmp_path, paper_rig):
    """30 frames of nothing detected: the replay says so, without an error from the batch summary."""
    from f2f_track.app.replay import replay, write_outputs
    from f2f_track.io.log import LogWriter, read_log

    nan = np.full((6, 3), np.nan)
    path = tmp_path / "nothing.jsonl"
    with LogWriter(path, paper_rig) as w:
        for j in range(30):
            body2cam = np.eye(4)
            body2cam[2, 3] = 2.5
            w.write(j / 15.0, nan, nan, body2cam=body2cam, shape_body=mean_shape())
    report = replay(read_log(path), paper_rig)
    assert {s.availability for s in report.summaries.values()} == {0.0}
    assert all(np.isnan(s.err_median_px) for s in report.summaries.values())
    written = write_outputs(report, read_log(path), paper_rig, tmp_path / "out")
    assert all(p.exists() for p in written)


def test_the_settling_time_counts_from_the_first_frame_whatever_the_clock(log, paper_rig):
    """A bag's clock starts at seconds since 1970: the first second must still be left out."""
    from f2f_track.app.evaluation import summarize

    m = evaluate("tracker", paper_rig, log.t_s, log.left, log.right, log.true_setpoint_px(paper_rig, 2.0))
    late = dataclasses.replace(m, t_s=m.t_s + 1.7e9)
    a, b = summarize(m), summarize(late)
    assert a.frames == b.frames < len(log.t_s) and a.availability == b.availability
    assert a.err_median_px == b.err_median_px


def test_the_tracker_s_event_counts_come_with_its_metrics(log, paper_rig):
    """Availability is traceable: the tracker's own counters (initialisations, losses, flips)
    travel with its metrics; a method without counters gives none."""
    m = evaluate("tracker", paper_rig, log.t_s, log.left, log.right)
    assert m.counters["initializations"] >= 1 and m.counters["stereo_factors"] > 0
    assert evaluate("per-frame", paper_rig, log.t_s, log.left, log.right).counters == {}
