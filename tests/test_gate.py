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
    assert gate.rejected == {"timestamp not increasing": 2, "timestamp not finite": 2, "bad detections": 3}
    assert "left[2, 2]" in caplog.text


def test_reset_forgets_time_only():
    gate = FrameGate()
    good = np.zeros((6, 3))
    gate.check(5.0, good, good)
    gate.check(4.0, good, good)
    gate.reset()
    assert gate.check(1.0, good, good) is not None and gate.rejected["timestamp not increasing"] == 1
