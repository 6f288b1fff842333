"""``f2f-track bench tracker``'s report: each figure of the bench and the ratio to the floor."""

from f2f_track.app.bench import TrackerBench
from f2f_track.app.cli.bench_tracker import report_lines


def test_the_report_gives_the_ratio_to_the_floor_and_the_memory_growth(paper_rig):
    r = TrackerBench(frames=900, duration_s=60.0, median_ms=2.0, p99_ms=4.0, floor_median_ms=0.5, floor_p99_ms=1.0,
                     rss_start_mb=100.0, rss_end_mb=101.5, peak_rss_mb=120.0, batch_frames=90, batch_fps=300.0,
                     covariance=True)  # fmt: skip
    lines = report_lines(r, paper_rig, 15.0, 10.0)
    assert lines[0].startswith("tracker bench: 900 frames (60 s at 15.0 Hz), sigma 10.0 px, covariance on")
    assert "  ratio         median     4.0 x     p99     4.0 x" in lines and "(growth +1.5 MiB)" in lines[4]
