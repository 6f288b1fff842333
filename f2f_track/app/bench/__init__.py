"""The benchmarks behind ``f2f-track bench ...``, one module each: :mod:`.tracker` (latency
against a bare GTSAM graph), :mod:`.accuracy` (every method on the simulated scenarios, the
causal bound), :mod:`.mocap` (motion-capture takes as the diver), :mod:`.servo` (the closed-loop
grid), :mod:`.detector` (keypoint models). They print figures; tests never assert timings.
"""

from f2f_track.app.bench.accuracy import AccuracyRow, CausalBoundRow, accuracy_row, bench_accuracy, bench_causal_bound
from f2f_track.app.bench.detector import DetectorBench, bench_detector, bench_detector_labels
from f2f_track.app.bench.mocap import (
    SCORED_DIMENSIONS,
    SHAPE_DIMENSIONS,
    TRACK_EVENTS,
    MocapRow,
    bench_mocap,
    data_only_shape,
    mocap_row,
    mocap_verdicts,
    take_dimensions,
)
from f2f_track.app.bench.servo import ServoRow, bench_servo, servo_row, servo_verdicts
from f2f_track.app.bench.tracker import TrackerBench, bench_tracker, floor_latencies_s, rss_mb

__all__ = ["AccuracyRow", "CausalBoundRow", "accuracy_row", "bench_accuracy", "bench_causal_bound", "DetectorBench",
           "bench_detector", "bench_detector_labels", "SCORED_DIMENSIONS", "SHAPE_DIMENSIONS", "TRACK_EVENTS",
           "MocapRow", "bench_mocap", "data_only_shape", "mocap_row", "mocap_verdicts", "take_dimensions", "ServoRow",
           "bench_servo", "servo_row", "servo_verdicts", "TrackerBench", "bench_tracker", "floor_latencies_s",
           "rss_mb"]  # fmt: skip
