"""Methods against the truth: the summary of a run, where its unavailable frames went, the rigid floor.

Assumptions: summed setpoint errors in pixels; a run's first second is not scored; available
means tracking or coasting.
"""

import numpy as np
import pytest

from f2f_track.anthropometry import mean_shape
from tests.app.frame_metrics import frame_metrics


def test_unavailable_seconds_per_status_after_the_first_second():
    from f2f_track.app.evaluation import summarize, unavailable_s

    status = ["initializing"] * 10 + ["tracking"] * 5 + ["lost"] * 3 + ["initializing"] * 2 + ["coasting"] * 4
    m = frame_metrics(status)
    got = unavailable_s(m)
    assert got.keys() == {"lost", "initializing"}  # the first second's initialisation left out, coasting available
    np.testing.assert_allclose([got["lost"], got["initializing"]], [0.3, 0.2])
    s = summarize(m)
    assert s.availability == pytest.approx(1.0 - 5 / s.frames)  # the same frames as the availability


def test_a_summary_counts_the_frames_after_the_first_second_and_ignores_missing_errors():
    from f2f_track.app.evaluation import FrameMetrics, summarize

    t = 10.0 + 0.1 * np.arange(30)
    err = np.r_[np.full(10, 1000.0), np.arange(20, dtype=float)]  # the first second's errors are not scored
    err[15] = np.nan  # a frame without an estimate
    status = np.array(["tracking"] * 30, dtype=object)
    status[20:25] = "lost"
    m = FrameMetrics("tracker", t, err, np.full(30, 2.0), np.full(30, 0.1), status, np.full(30, 2e-3), rejected=3)
    s = summarize(m)
    scored = np.delete(np.arange(20, dtype=float), 5)
    assert s.frames == 20 and s.availability == pytest.approx(15 / 20) and s.rejected == 3
    assert s.err_median_px == pytest.approx(np.median(scored)) and s.err_mean_px == pytest.approx(scored.mean())
    assert s.rot_median_deg == 2.0 and s.latency_median_ms == pytest.approx(2.0) and s.frames_per_s == pytest.approx(500)


def test_the_rigid_floor_is_zero_for_a_body_that_does_not_move(paper_rig):
    from f2f_track.app.evaluation import rigid_floor_errors
    from f2f_track.ibvs.setpoint import setpoint

    shape = mean_shape()
    truth = np.repeat(setpoint(shape, paper_rig.left, 2.0).px[None], 4, axis=0)
    np.testing.assert_allclose(rigid_floor_errors(np.repeat(shape[None], 4, axis=0), truth, paper_rig.left), 0.0,
                               atol=1e-9)  # fmt: skip
    moved = shape.copy()
    moved[:, 0] *= 1.2  # a wider body in half the frames: the mean shape fits neither exactly
    both = rigid_floor_errors(np.stack([shape, moved, shape, moved]), truth, paper_rig.left)
    assert (both > 0.1).all()
