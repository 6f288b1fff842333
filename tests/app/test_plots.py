"""The replay figures: what they show, checked on their data rather than their pixels."""

from __future__ import annotations

import numpy as np

from f2f_track.app.plots import _missing_spans
from f2f_track.io.log import Log


def test_spans_where_a_keypoint_is_missing_cover_exactly_those_frames():
    n = 10
    det = np.tile(np.array([[100.0, 100.0, 0.9]]), (n, 6, 1))
    left, right = det.copy(), det.copy()
    left[3:5, 2] = np.nan  # a shoulder hidden in frames 3-4
    right[8, 0, 2] = 0.01  # the nose below the cut-off in frame 8 (the last but one)
    right[9, 1] = np.nan
    log = Log(t_s=np.arange(n) * 0.1, left=left, right=right)
    spans = _missing_spans(log)
    assert len(spans) == 2
    assert np.allclose(spans[0], (0.3, 0.5)) and np.allclose(spans[1], (0.8, 1.0))


def test_the_demo_figures_are_written(tmp_path):
    from f2f_track.app.cli import main

    assert main(["demo", "--out", str(tmp_path), "--method", "tracker"]) in (0, None)
    for name in ("setpoints.png", "error.png", "status.png"):
        p = tmp_path / "side_on_10px" / name
        assert p.is_file() and p.stat().st_size > 10_000  # a drawn figure, not an empty canvas


def test_each_servo_run_has_its_own_line():
    """The tracker runs once per camera-motion source: every (method, camera motion) is drawn
    differently, and the legend can tell them apart."""
    from types import SimpleNamespace

    from f2f_track.app.cli.common import CAMERA_MOTIONS
    from f2f_track.app.plots import servo_style

    runs = [SimpleNamespace(method=m, spec=SimpleNamespace(camera_motion="none"))
            for m in ("perfect", "kalman", "per-frame")]  # fmt: skip
    runs += [SimpleNamespace(method="tracker", spec=SimpleNamespace(camera_motion=c)) for c in CAMERA_MOTIONS]
    styles = [tuple(sorted(servo_style(r).items())) for r in runs]
    assert len(set(styles)) == len(styles)
