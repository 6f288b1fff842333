"""The frame gate: rejects and counts, never raises."""

import numpy as np

from f2f_track.gate import FrameGate


def test_rejections_are_counted_by_reason(caplog):
    gate = FrameGate()
    good = np.ones((6, 3)) * 0.5
    bad = good.copy()
    bad[2, 2] = 3.0
    assert gate.check(0.0, good, good) is not None
    assert gate.check(0.0, good, good) is None  # repeated timestamp
    assert gate.check(-1.0, good, good) is None  # backwards
    assert gate.check(float("nan"), good, good) is None
    assert gate.check("soon", good, good) is None
    assert gate.check(0.1, bad, good) is None
    assert gate.check(0.2, good, np.full((6, 3), np.inf)) is None
    assert gate.check(0.3, good[:4], good) is None
    frame = gate.check(0.4, good, good)
    assert frame is not None and frame.t_s == 0.4 and gate.last_t_s == 0.4
    assert gate.rejected == {"timestamp too close": 1, "timestamp jump": 1, "timestamp not finite": 2,
                             "bad detections": 3}  # fmt: skip
    assert "left[2, 2]" in caplog.text


def test_reset_forgets_time_only():
    gate = FrameGate()
    good = np.zeros((6, 3))
    gate.check(5.0, good, good)
    gate.check(4.0, good, good)
    gate.reset()
    assert gate.check(1.0, good, good) is not None and gate.rejected["timestamp jump"] == 1


GOOD = np.full((6, 3), 0.5)


def test_numbers_of_any_type_and_size_are_rejected_not_raised():
    gate = FrameGate()
    for t in (10**400, -(10**400), 1e308, -1e300, 2e11, None, [1.0], "1e999", complex(1, 1), float("inf")):
        assert gate.check(t, GOOD, GOOD) is None
    assert gate.rejected == {"timestamp not finite": 7, "timestamp out of range": 3}
    assert gate.check(np.float32(1.5), GOOD, GOOD).t_s == 1.5 and gate.check(2, GOOD, GOOD).t_s == 2.0


def test_frames_a_millisecond_apart_are_skipped_and_counted():
    gate = FrameGate()
    accepted = [gate.check(t, GOOD, GOOD) is not None for t in (0.0, 0.0005, 0.001, 0.0667, 0.0668)]
    assert accepted == [True, False, False, True, False]
    assert gate.rejected == {"timestamp too close": 3}


def test_one_corrupt_timestamp_costs_one_frame_not_the_stream():
    gate = FrameGate()
    ts = [0.0, 0.0667, 1e6, 0.1333, 0.2, 0.2667]  # one frame a million seconds ahead
    out = [gate.check(t, GOOD, GOOD) for t in ts]
    assert [f is not None for f in out] == [True, True, False, True, True, True]
    assert not any(f.restart for f in out if f is not None) and gate.restarts == 0
    assert gate.rejected == {"timestamp jump": 1}


def test_a_real_jump_is_confirmed_by_the_next_frame_and_restarts():
    gate = FrameGate()
    out = [gate.check(t, GOOD, GOOD) for t in (0.0, 0.0667, 500.0, 500.0667, 500.1333)]
    assert [f is not None for f in out] == [True, True, False, True, True]
    assert out[3].restart and not out[4].restart and gate.restarts == 1
    back = [gate.check(t, GOOD, GOOD) for t in (3.0, 3.0667)]  # a clock reset backwards
    assert back[0] is None and back[1].restart and gate.restarts == 2


def test_each_rejection_is_logged_with_the_offending_value(caplog):
    import logging

    caplog.set_level(logging.WARNING, logger="f2f_track")
    gate = FrameGate()
    good = np.full((6, 3), 0.5)
    bad_right = good.copy()
    bad_right[4, 1] = np.inf
    gate.check(0.0, good, good)
    gate.check("soon", good, good)
    gate.check(2e12, good, good)
    gate.check(0.001, good, good)
    gate.check(500.0, good, good)
    gate.check(0.2, good, bad_right)
    logged = [r.getMessage() for r in caplog.records]
    assert logged == [
        "frame rejected (timestamp not finite): t_s = 'soon'",
        "frame rejected (timestamp out of range): t_s = 2e+12 s (more than 1e+11 s)",
        "frame rejected (timestamp too close): t_s = 0.001 only 0.001 s after 0.0",
        "frame rejected (timestamp jump): t_s = 500.0 after 0.0; kept if the next frame follows it",
        logged[4],
    ]
    assert logged[4].startswith("frame rejected (bad detections): t_s = 0.2: right[4, 1]")


def test_the_interval_limits_are_inclusive_and_a_minute_is_the_default_jump():
    good = np.zeros((6, 3))
    gate = FrameGate(min_interval_s=0.25, max_jump_s=4.0)
    assert gate.check(0.0, good, good) is not None
    assert gate.check(0.25, good, good) is not None  # exactly min_interval_s later
    assert gate.check(4.25, good, good) is not None  # exactly max_jump_s later
    default = FrameGate()
    default.check(0.0, good, good)
    assert default.check(60.5, good, good) is None and default.rejected["timestamp jump"] == 1
    assert FrameGate(min_interval_s=0.0).check(0.0, good, good).restart is False


def test_the_gate_settings_are_checked():
    import pytest

    for lo, hi in ((0.1, 0.1), (-0.1, 1.0), (2.0, 1.0)):
        with pytest.raises(ValueError, match="min_interval_s < max_jump_s"):
            FrameGate(lo, hi)
