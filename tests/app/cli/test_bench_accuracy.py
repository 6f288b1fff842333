"""The data-only bound of the motion-capture bench: what the data alone allow."""

from tests.app.frame_metrics import frame_metrics


def test_the_mocap_report_names_why_a_run_was_unavailable():
    from f2f_track.app.bench import MocapRow
    from f2f_track.app.cli.bench_accuracy import unavailable_lines
    from f2f_track.app.evaluation import summarize

    low = summarize(frame_metrics(["tracking"] * 15 + ["lost"] * 3 + ["initializing"] * 2))
    full = summarize(frame_metrics(["tracking"] * 20))
    rows = [MocapRow("take_a", "side_on", 2.0, (low,), 1.0, {}, 1.0, {"lost": 0.3, "initializing": 0.2},
                     {"initializations": 2, "lost": 1, "mirror_flips": 0, "mirror_flips_refused": 0}),
            MocapRow("take_b", "side_on", 2.0, (full,), 1.0, {}, 1.0, {}, {"initializations": 1})]  # fmt: skip
    out = "\n".join(unavailable_lines(rows))
    assert "in 1 of 2 runs" in out
    assert "take_a" in out and "lost 0.3 s, initializing 0.2 s" in out and "2 init, 1 lost, 0/0 flips" in out
    assert "take_b" not in out
