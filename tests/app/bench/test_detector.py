"""The detector bench times a model alone and end to end, and reports its figures (tests never
assert timings)."""

import numpy as np

from f2f_track.app.bench import DetectorBench, bench_detector
from f2f_track.detect import RENDER_MODEL


def test_frames_per_second_are_those_of_the_median_frame():
    assert DetectorBench("m", (256, 256), 20.0, 30.0, 50.0, 80.0, 90).frames_per_s == 20.0


def test_a_short_bench_of_the_render_model_reports_its_input_and_figures(paper_rig):
    r = bench_detector(paper_rig, RENDER_MODEL, frames=12)
    assert r.model.endswith("f2f_diver_small.onnx") and r.frames == 12 and len(r.input_size) == 2
    assert all(np.isfinite(v) and v > 0 for v in (r.images_per_s, r.detect_pair_median_ms, r.frame_median_ms))
