"""``f2f-track bench detector``: a keypoint model's speed alone and end to end on a rendered
dive, and its accuracy on labelled images."""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

import numpy as np

from f2f_track.geometry.rig import StereoRig
from f2f_track.sim.detector import DetectorModel
from f2f_track.sim.scenarios import SCENARIOS, make_scenario
from f2f_track.tracker import Tracker

__all__ = ["DetectorBench", "bench_detector", "bench_detector_labels"]


@dataclass(frozen=True)
class DetectorBench:
    model: str
    input_size: tuple[int, int]
    images_per_s: float
    detect_pair_median_ms: float
    frame_median_ms: float
    frame_p99_ms: float
    frames: int

    @property
    def frames_per_s(self) -> float:
        return 1e3 / self.frame_median_ms


def bench_detector(rig: StereoRig, model_path=None, frames: int = 90, seed: int = 0) -> DetectorBench:
    """Images per second of the model alone (a heatmap model at its input size, batches of two
    as a stereo frame goes; MoveNet, or a two-stage model's landmark network, on one crop), and the
    end-to-end latency per stereo frame (preprocess, detect both views, decode, track) on a
    rendered dive; rendering is not timed. ``model_path`` None: the default model."""
    from f2f_track.detect import load_detector
    from f2f_track.detect.blazepose import LANDMARK_SIZE, BlazePoseDetector
    from f2f_track.detect.movenet import INPUT_SIZE, MoveNetDetector
    from f2f_track.sim.scenes import scenario_frames

    det = load_detector(model_path)
    if isinstance(det, BlazePoseDetector):
        size = (LANDMARK_SIZE, LANDMARK_SIZE)
        session, shape, per_run, dtype = det._lmk, (1, LANDMARK_SIZE, LANDMARK_SIZE, 3), 1, np.float32
    elif isinstance(det, MoveNetDetector):
        size = (INPUT_SIZE, INPUT_SIZE)
        session, shape, per_run, dtype = det.session, (1, INPUT_SIZE, INPUT_SIZE, 3), 1, np.int32
    else:
        W, H = size = det.card.input_size
        session, per_run, dtype = det.session, 2, np.float32
        shape = (2, 3, H, W) if det.card.input_layout == "NCHW" else (2, H, W, 3)
    feed = {session.get_inputs()[0].name: np.zeros(shape, dtype)}
    session.run(None, feed)
    reps = 20
    t0 = time.perf_counter()
    for _ in range(reps):
        session.run(None, feed)
    images_per_s = per_run * reps / (time.perf_counter() - t0)
    spec = dataclasses.replace(SCENARIOS["station_keeping"], duration_s=frames / 15.0)
    sc = make_scenario(spec, rig, DetectorModel(), seed=seed)
    tracker = Tracker(rig)
    pair, total = [], []
    for frame in scenario_frames(sc, seed=seed):
        t0 = time.perf_counter()
        left, right = det.stereo(frame.left, frame.right)
        t1 = time.perf_counter()
        tracker.update(frame.t_s, left, right)
        t2 = time.perf_counter()
        pair.append(t1 - t0)
        total.append(t2 - t0)
    total_ms = np.array(total[10:]) * 1e3
    return DetectorBench(str(det.source), size, float(images_per_s), float(np.median(pair[10:]) * 1e3),
                         float(np.median(total_ms)), float(np.percentile(total_ms, 99)), len(total))  # fmt: skip


def bench_detector_labels(models, labels, images=None, bodyparts=None, looks=("clear",), preprocess="none",
                          progress=None) -> list[dict]:  # fmt: skip
    """Each model (None: the default) on every labelled person of ``labels`` (COCO keypoint
    JSON or DeepLabCut labelled-data CSV files, :func:`~f2f_track.io.labels.read_labels`;
    ``images`` the folder of each, by default beside it or DeepLabCut's project folder), through each underwater look
    of :data:`~f2f_track.sim.render.WATER_LOOKS` and the ``preprocess`` of
    :data:`~f2f_track.app.detector_eval.PREPROCESS`. One row per (model, look): the
    :class:`~f2f_track.app.detector_eval.DetectorScore` fields, with ``model``, ``look``, the
    ``pcutoff`` used (the card's) and ``preprocess``."""
    from f2f_track.app.detector_eval import detect_people, score
    from f2f_track.detect import load_detector
    from f2f_track.detect.imaging import PREPROCESS
    from f2f_track.io.labels import read_labels
    from f2f_track.sim.render import underwater_look

    images = [None] * len(labels) if images is None else list(images)
    people = [p for f, d in zip(labels, images, strict=True) for p in read_labels(f, d, bodyparts)]
    pre = PREPROCESS[preprocess]
    rows = []
    for model in models:
        det = load_detector(model)
        for look in looks:

            def transform(im, look=look):
                im = underwater_look(im, look)
                return im if pre is None else pre(im)

            results = detect_people(det, people, transform=transform, progress=progress)
            s = score(results, det.card.pcutoff)
            rows.append({"model": str(det.source), "look": look, "preprocess": preprocess,
                         "pcutoff": det.card.pcutoff, **s.as_dict()})  # fmt: skip
    return rows
