"""The tracker bench runs its parts and reports each figure (tests never assert timings)."""

import numpy as np

from f2f_track.app.bench import bench_tracker, floor_latencies_s, rss_mb


def test_the_floor_times_every_update_of_the_bare_graph():
    lat = floor_latencies_s(30, 15.0, 1.5, np.random.default_rng(0))
    assert lat.shape == (30,) and (lat > 0).all()


def test_a_short_bench_reports_every_figure(paper_rig):
    r = bench_tracker(paper_rig, duration_s=8.0, batch_s=3.0, covariance=False)
    assert 100 < r.frames <= 120 and r.batch_frames > 0 and not r.covariance  # 8 s at 15 Hz, a few dropped
    values = [r.median_ms, r.p99_ms, r.floor_median_ms, r.floor_p99_ms, r.rss_start_mb, r.rss_end_mb, r.batch_fps]
    assert all(np.isfinite(v) and v > 0 for v in values) and r.p99_ms >= r.median_ms
    assert rss_mb() > 0
