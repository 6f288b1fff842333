"""A tracker's per-frame metrics with given statuses, for the tests of the summaries and reports."""

from __future__ import annotations

import numpy as np


def frame_metrics(status, dt=0.1):
    from f2f_track.app.evaluation import FrameMetrics

    n = len(status)
    nan = np.full(n, np.nan)
    return FrameMetrics("tracker", 100.0 + dt * np.arange(n), nan, nan, nan, np.array(status, dtype=object),
                        np.full(n, 1e-3))  # fmt: skip
