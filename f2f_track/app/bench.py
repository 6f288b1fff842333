"""Benchmarks that print figures (``f2f-track bench ...``); tests never assert timings.

``tracker``: ``Tracker.update`` latency (median, p99) and resident-memory growth over a long
generated log, the latency of a bare GTSAM fixed-lag graph with six landmarks and one stereo
factor each per frame (the floor), their ratio, and the batch smoother's frames per second.
"""

from __future__ import annotations

import dataclasses
import gc
import resource
import time
from dataclasses import dataclass, field
from pathlib import Path

import gtsam
import numpy as np

from f2f_track.app.parallel import SERIAL, run_tasks
from f2f_track.geometry.rig import StereoRig
from f2f_track.graph import keys, noise
from f2f_track.keypoints import NECK, NOSE_BRIDGE
from f2f_track.sim.detector import DetectorModel
from f2f_track.sim.scenarios import SCENARIOS, make_scenario
from f2f_track.tracker import Tracker

__all__ = ["TrackerBench", "DetectorBench", "CausalBoundRow", "ServoRow", "bench_tracker", "bench_detector",
           "bench_causal_bound", "bench_servo", "servo_verdicts", "bench_mocap", "MocapRow", "mocap_verdicts",
           "floor_latencies_s", "rss_mb"]  # fmt: skip


def rss_mb() -> float:
    """Current resident set size of this process, MiB (Linux /proc)."""
    pages = int(Path("/proc/self/statm").read_text().split()[1])
    return pages * resource.getpagesize() / 2**20


@dataclass(frozen=True)
class TrackerBench:
    frames: int
    duration_s: float
    median_ms: float
    p99_ms: float
    floor_median_ms: float
    floor_p99_ms: float
    rss_start_mb: float
    rss_end_mb: float
    peak_rss_mb: float
    batch_frames: int
    batch_fps: float
    covariance: bool
    camera_motion: bool = False


def floor_latencies_s(frames: int, rate_hz: float, lag_s: float, rng: np.random.Generator) -> np.ndarray:
    """Per-update seconds of the bare graph: a pose per frame, six shared landmarks, one Huber
    stereo factor per landmark per frame, a between factor, an iSAM2 fixed-lag smoother."""
    K = gtsam.Cal3_S2Stereo(464.0, 464.0, 0.0, 320.0, 240.0, 0.091)
    landmarks = rng.uniform(-0.3, 0.3, (6, 3))
    pose = gtsam.Pose3(gtsam.Rot3(), np.array([0.0, 0.0, -2.5]))
    camera = gtsam.StereoCamera(pose, K)
    model = noise.robust(noise.stereo_px(2.0), "huber", 1.345)
    smoother = gtsam.IncrementalFixedLagSmoother(lag_s, gtsam.ISAM2Params())
    out = np.empty(frames)
    for i in range(frames):
        graph, values, stamps = gtsam.NonlinearFactorGraph(), gtsam.Values(), gtsam.FixedLagSmootherKeyTimestampMap()
        t = i / rate_hz
        if i == 0:
            graph.add(gtsam.PriorFactorPose3(keys.pose(0), pose, noise.isotropic(6, 1.0)))
            for k in range(6):
                graph.add(gtsam.PriorFactorPoint3(keys.landmark(0, k), landmarks[k], noise.isotropic(3, 0.1)))
                values.insert(keys.landmark(0, k), landmarks[k])
        else:
            graph.add(gtsam.BetweenFactorPose3(keys.pose(i - 1), keys.pose(i), gtsam.Pose3(), noise.isotropic(6, 0.05)))
        for k in range(6):
            m = camera.project(landmarks[k])
            z = gtsam.StereoPoint2(*(np.array([m.uL(), m.uR(), m.v()]) + rng.normal(0.0, 2.0, 3)))
            graph.add(gtsam.GenericStereoFactor3D(z, model, keys.pose(i), keys.landmark(0, k), K))
            stamps.insert((keys.landmark(0, k), t))
        values.insert(keys.pose(i), pose)
        stamps.insert((keys.pose(i), t))
        t0 = time.perf_counter()
        smoother.update(graph, values, stamps)
        smoother.calculateEstimatePose3(keys.pose(i))
        out[i] = time.perf_counter() - t0
    return out


def _long_scenario(rig: StereoRig, duration_s: float, rate_hz: float, sigma_px: float, seed: int):
    spec = dataclasses.replace(SCENARIOS["station_keeping"], duration_s=duration_s, rate_hz=rate_hz)
    return make_scenario(spec, rig, DetectorModel(sigma_px=sigma_px), seed=seed)


def bench_tracker(
    rig: StereoRig,
    duration_s: float = 3600.0,
    rate_hz: float = 15.0,
    sigma_px: float = 10.0,
    batch_s: float = 60.0,
    covariance: bool = True,
    seed: int = 0,
    progress=None,
    camera_motion: bool = False,
) -> TrackerBench:
    """Run the tracker over a generated ``duration_s`` log and the floor over as many frames.

    ``progress``, if given, is called with the number of frames done (for a progress bar);
    ``camera_motion``: the tracker is also given the hovering robot's motion each frame.
    """
    sc = _long_scenario(rig, duration_s, rate_hz, sigma_px, seed)
    motions = sc.camera_motions() if camera_motion else [None] * sc.t_s.size
    sigma_rig = DetectorModel(sigma_px=sigma_px).sigma_at(rig.size[0])  # the estimators work in the rig's pixels
    tracker = Tracker(rig, sigma_px=sigma_rig, covariance=covariance)
    lat = np.empty(sc.t_s.size)
    gc.collect()
    rss_start = None
    for j in range(sc.t_s.size):
        t0 = time.perf_counter()
        tracker.update(sc.t_s[j], sc.left[j], sc.right[j], camera_motion=motions[j])
        lat[j] = time.perf_counter() - t0
        if j == min(300, sc.t_s.size - 1):  # after the smoother's window has filled
            rss_start = rss_mb()
        if progress is not None and j % 500 == 0:
            progress(j)
    rss_end = rss_mb()
    lag_s = tracker.config.smoother.lag_s
    floor = floor_latencies_s(min(sc.t_s.size, 3000), rate_hz, lag_s, np.random.default_rng(seed))
    short = _long_scenario(rig, batch_s, rate_hz, sigma_px, seed + 1)
    offline = Tracker(rig, sigma_px=sigma_rig, covariance=False, keep_history=True)
    for j in range(short.t_s.size):
        offline.update(short.t_s[j], short.left[j], short.right[j])
    t0 = time.perf_counter()
    n_batch = len(offline.smooth())
    batch_fps = n_batch / (time.perf_counter() - t0)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    warm = lat[min(100, lat.size - 1) :]
    return TrackerBench(
        frames=int(sc.t_s.size), duration_s=duration_s, median_ms=float(np.median(warm) * 1e3),
        p99_ms=float(np.percentile(warm, 99) * 1e3), floor_median_ms=float(np.median(floor[100:]) * 1e3),
        floor_p99_ms=float(np.percentile(floor[100:], 99) * 1e3), rss_start_mb=float(rss_start),
        rss_end_mb=float(rss_end), peak_rss_mb=float(peak), batch_frames=n_batch, batch_fps=float(batch_fps),
        covariance=covariance, camera_motion=camera_motion,
    )  # fmt: skip


@dataclass(frozen=True)
class AccuracyRow:
    """One scenario at one noise level: every method's summary, and the tracker's batch median."""

    scenario: str
    sigma_px: float
    summaries: tuple  # Summary per method, in evaluation.METHODS order
    batch_median_px: float


def accuracy_row(rig: StereoRig, name: str, sigma: float, seed: int = 1, standoff_m: float = 2.0) -> AccuracyRow:
    """One cell of :func:`bench_accuracy`: scenario ``name`` at noise ``sigma``, every method."""
    from f2f_track.app.evaluation import METHODS, run_method, summarize

    detector = DetectorModel(sigma_px=sigma)
    sc = make_scenario(name, rig, detector, seed=seed)
    sigma_rig = detector.sigma_at(rig.size[0])
    runs = {m: run_method(m, sc, standoff_m, sigma_rig, batch=(m == "tracker")) for m in METHODS}
    b = runs["tracker"].batch.setpoint_err_px[sc.t_s >= 1.0]
    return AccuracyRow(name, sigma, tuple(summarize(runs[m]) for m in METHODS), float(np.median(b[np.isfinite(b)])))


def bench_accuracy(rig: StereoRig, sigmas_px=(2.0, 10.0), seed: int = 1, standoff_m: float = 2.0,
                   scheduler: str | None = SERIAL, workers: int | None = None,
                   progress=None) -> list[AccuracyRow]:  # fmt: skip
    """All scenarios of :data:`~f2f_track.sim.scenarios.SCENARIOS` with the default detector
    model (outliers, swaps, dropouts, occlusion) at each noise level; the tracker also in batch.
    The cells run on ``scheduler`` (:func:`f2f_track.app.parallel.run_tasks`); the rows are the
    same whichever it is, in this order."""
    cells = [(rig, name, sigma, seed, standoff_m) for sigma in sigmas_px for name in SCENARIOS]
    return run_tasks(accuracy_row, cells, [f"{c[1]} at {c[2]:g} px" for c in cells], scheduler, workers, progress)


@dataclass(frozen=True)
class CausalBoundRow:
    """One scenario at one noise level, at frames sampled once a second after the first: the
    causal tracker's median summed setpoint error, the bound (each sampled frame re-solved in
    batch from the frames up to it, :meth:`Tracker.smooth` ``until_t_s``), the whole log's batch."""

    scenario: str
    sigma_px: float
    frames: int
    causal_median_px: float
    bound_median_px: float
    batch_median_px: float


def bench_causal_bound(rig: StereoRig, sigmas_px=(2.0, 10.0), seed: int = 1, standoff_m: float = 2.0,
                       every_s: float = 1.0) -> list[CausalBoundRow]:  # fmt: skip
    """How far the causal tracker is from the best estimate its model allows without later
    frames, and how far that is from the whole log's batch solution (which sees the future)."""
    from f2f_track.baselines.methods import make_method
    from f2f_track.metrics import summed_setpoint_error_px

    rows = []
    for sigma in sigmas_px:
        for name in SCENARIOS:
            detector = DetectorModel(sigma_px=sigma)
            sc = make_scenario(name, rig, detector, seed=seed)
            tracker = make_method("tracker", rig, standoff_m, detector.sigma_at(rig.size[0]), keep_history=True)
            causal = [tracker.update(t, sc.left[j], sc.right[j]) for j, t in enumerate(sc.t_s)]
            batch = {e.t_s: e for e in tracker.smooth()}
            truth = sc.true_setpoint_px(standoff_m)
            samples = np.unique(np.searchsorted(sc.t_s, np.arange(1.0, sc.t_s[-1], every_s)))
            err = []
            for j in samples:
                t = float(sc.t_s[j])
                if causal[j] is None or t not in batch:
                    continue
                bound = tracker.smooth(until_t_s=t)[-1]
                err.append([summed_setpoint_error_px(e.setpoint_px, truth[j]) for e in (causal[j], bound, batch[t])])
            med = np.median(np.array(err), axis=0)
            rows.append(CausalBoundRow(name, sigma, len(err), *(float(m) for m in med)))
    return rows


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


@dataclass(frozen=True)
class ServoRow:
    """One closed-loop run of ``f2f-track bench servo``: where, what, and its summary."""

    rig: str
    pose: str
    motion: str
    sigma_px: float
    camera_motion: str
    summary: object  # f2f_track.sim.servo.ServoSummary


def servo_row(rig_name: str, rig: StereoRig, pose: str, motion: str, sigma: float, method: str, camera_motion: str,
              seed: int = 1, duration_s: float = 40.0) -> ServoRow:  # fmt: skip
    """One run of :func:`bench_servo`."""
    from f2f_track.sim.servo import ServoSpec, run_servo, summarize_servo

    spec = ServoSpec(pose=pose, motion=motion, duration_s=duration_s, detector=DetectorModel(sigma_px=sigma),
                     camera_motion=camera_motion)  # fmt: skip
    run = run_servo(method, rig, spec, seed=seed)
    return ServoRow(rig_name, pose, motion, sigma, camera_motion, summarize_servo(run))


def bench_servo(rigs: dict, poses, sigmas_px, motions=("hover",), methods=("perfect", "tracker", "kalman", "per-frame"),
                camera_motions=("none", "odometry"), seed: int = 1, duration_s: float = 40.0,
                progress=None, scheduler: str | None = SERIAL,
                workers: int | None = None) -> list[ServoRow]:  # fmt: skip
    """The closed-loop grid: every rig (name -> StereoRig) x pose x diver motion x noise, each
    method; the tracker once per ``camera_motions`` entry (the others never use it). The runs go
    to ``scheduler`` (:func:`f2f_track.app.parallel.run_tasks`); the rows are the same whichever
    it is, in this order."""
    runs = [(rig_name, rig, pose, motion, sigma, method, cm, seed, duration_s)
            for rig_name, rig in rigs.items() for pose in poses for motion in motions for sigma in sigmas_px
            for method in methods for cm in (camera_motions if method == "tracker" else ("none",))]  # fmt: skip
    names = [f"{r[0]} {r[2]} {r[3]} {r[4]:g} px {r[5]} ({r[6]})" for r in runs]
    return run_tasks(servo_row, runs, names, scheduler, workers, progress)


def servo_verdicts(rows: list[ServoRow], methods) -> list[dict]:
    """Per ``(method, camera_motion)`` of ``methods``, against the perfect-perception row of the
    same rig, pose, motion and noise: runs converged where the reference converged, runs whose
    face-to-face fraction is within 10 % of the reference's, runs with more frames out of view
    than the reference plus 2 % of the frames, and the closest approach (m)."""
    perfect = {(r.rig, r.pose, r.motion, r.sigma_px): r.summary for r in rows if r.summary.method == "perfect"}
    out = []
    for method, cm in methods:
        mine = [r for r in rows if r.summary.method == method and r.camera_motion == cm]
        if not mine:
            continue
        ref = [perfect[(r.rig, r.pose, r.motion, r.sigma_px)] for r in mine]
        out.append({
            "method": method, "camera_motion": cm, "runs": len(mine),
            "reference_converged": sum(p.converged for p in ref),
            "converged": sum(r.summary.converged and p.converged for r, p in zip(mine, ref, strict=True)),
            "within_10pct": sum(p.face_frac_second_half - r.summary.face_frac_second_half
                                <= 0.1 * p.face_frac_second_half for r, p in zip(mine, ref, strict=True)),
            "more_out_of_view": sum(r.summary.out_of_view_frames > p.out_of_view_frames + 0.02 * r.summary.frames
                                    for r, p in zip(mine, ref, strict=True)),
            "min_distance_m": min(r.summary.min_distance_m for r in mine),
        })  # fmt: skip
    return out


TRACK_EVENTS = ("initializations", "lost", "mirror_flips", "mirror_flips_refused")


@dataclass(frozen=True)
class MocapRow:
    """One motion-capture take in one pose at one noise level: every method's summary (against
    the instantaneous true setpoint), the take's rigid floor (median over the frames after the
    first second) and the tracker's learned shape against the take's mean shape (relative errors
    of shoulder width, hip width and torso length, at the last estimate; and of the
    neck-to-nose-bridge distance against its mean over the frames: the head turns about the
    neck, so its mean shape's nose is nearer the neck than the nose ever is).

    ``data_bound_median_px``: what the data alone allow, the setpoint error of a prior-free shape
    estimated with the true body frame known in every frame (:func:`data_only_shape`), median
    after the first second; where it is far above the floor, no estimator reaches the floor
    without a prior deciding what the data do not show (a hidden side, a depth).

    ``shape_median_rel_err``: the same relative errors of the median over the tracker's
    estimates after the first second (one frame's shape follows the articulation; the median is
    the shape the track learned); ``data_shape_rel_err``: of the data-only shape, where the data
    alone get each dimension right.

    ``unavailable_s`` and ``events``: why the tracker's availability is what it is, the seconds
    after the first in each unavailable status and its counts of :data:`TRACK_EVENTS` (every
    initialisation, the first included; a flip re-initialises, so its frames are
    ``initializing``)."""

    take: str
    pose: str
    sigma_px: float
    summaries: tuple
    floor_median_px: float
    shape_rel_err: dict
    data_bound_median_px: float = float("nan")
    unavailable_s: dict = field(default_factory=dict)  # the tracker's, :func:`f2f_track.app.evaluation.unavailable_s`
    events: dict = field(default_factory=dict)  # the tracker's initialisations, losses and mirror flips (TRACK_EVENTS)
    shape_median_rel_err: dict = field(default_factory=dict)  # as shape_rel_err, each dimension's median after 1 s
    data_shape_rel_err: dict = field(default_factory=dict)  # as shape_rel_err, of the data-only shape


def data_only_shape(rig: StereoRig, left, right, body2cam) -> np.ndarray:
    """The shape (6, 3) the data alone give when the body frame is known: each frame's
    triangulated keypoints mapped into its true body frame (``body2cam`` (N, 4, 4)), the
    per-keypoint median over the frames; NaN for a keypoint no frame triangulates."""
    import warnings

    from f2f_track.geometry.body import invert_transform, transform_points
    from f2f_track.geometry.stereo import triangulate

    pts = [transform_points(invert_transform(T), triangulate(rig, left[j], right[j]).P_cam)
           for j, T in enumerate(body2cam)]  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # a keypoint never triangulated stays NaN
        return np.nanmedian(np.array(pts).reshape(-1, 6, 3), axis=0)


SHAPE_DIMENSIONS = ("shoulder_width", "hip_width", "torso_length", "neck_to_nose_bridge")
# the dimensions issue 11 scores (within 5 % at 2 px, 10 % at 10 px); the head's is reported beside them
SCORED_DIMENSIONS = SHAPE_DIMENSIONS[:3]


def _dimensions(S: np.ndarray) -> np.ndarray:
    """:data:`SHAPE_DIMENSIONS` (4,) of a shape (6, 3), metres."""
    from f2f_track.anthropometry import torso_length

    return np.array([np.linalg.norm(S[2] - S[3]), np.linalg.norm(S[4] - S[5]), torso_length(S),
                     np.linalg.norm(S[NOSE_BRIDGE] - S[NECK])])  # fmt: skip


def take_dimensions(shape_body) -> np.ndarray:
    """A take's :data:`SHAPE_DIMENSIONS` (4,), metres, from its body-frame keypoints (N, 6, 3):
    the widths and torso length of its mean shape, and the mean of each frame's
    neck-to-nose-bridge distance (a head turns about the neck: the mean shape's nose, an average
    of points on a sphere, lies nearer the neck than the nose ever does)."""
    S = np.asarray(shape_body, dtype=np.float64)
    out = _dimensions(S.mean(axis=0))
    out[3] = float(np.linalg.norm(S[:, NOSE_BRIDGE] - S[:, NECK], axis=1).mean())
    return out


def mocap_row(rig: StereoRig, path, pose: str, sigma: float, seed: int = 1, standoff_m: float = 2.0,
              duration_s: float = 30.0) -> MocapRow:  # fmt: skip
    """One cell of :func:`bench_mocap`: take ``path`` in ``pose`` at noise ``sigma``."""
    from f2f_track.app.evaluation import METHODS, rigid_floor_errors, run_method, summarize, unavailable_s
    from f2f_track.io.bvh import read_bvh
    from f2f_track.sim.mocap import mocap_scenario, take_keypoints

    take = take_keypoints(read_bvh(path))
    detector = DetectorModel(sigma_px=sigma)
    sc = mocap_scenario(take, rig, pose, detector, seed, duration_s)
    sigma_rig = detector.sigma_at(rig.size[0])
    runs = {m: run_method(m, sc, standoff_m, sigma_rig, keep_estimates=(m == "tracker")) for m in METHODS}
    after = sc.t_s >= 1.0
    truth_px = sc.true_setpoint_px(standoff_m)
    floor = rigid_floor_errors(sc.shape_body, truth_px, rig.left, standoff_m)
    last = next((e for e in reversed(runs["tracker"].estimates) if e is not None), None)
    truth = take_dimensions(sc.shape_body)
    rel = _dimensions(last.shape_body) / truth - 1.0 if last is not None else np.full(len(truth), np.nan)
    settled = [e.shape_body for e, a in zip(runs["tracker"].estimates, after, strict=True) if a and e is not None]
    rel_median = (np.median([_dimensions(S) for S in settled], axis=0) / truth - 1.0 if settled
                  else np.full(len(truth), np.nan))  # fmt: skip
    data_shape = data_only_shape(rig, sc.left[after], sc.right[after], sc.body2cam[after])
    rel_data = _dimensions(data_shape) / truth - 1.0  # NaN where a keypoint was never triangulated
    bound = float("inf")
    if np.isfinite(data_shape).all():  # the one shape against every frame, as the floor's mean shape is
        bound = float(np.median(rigid_floor_errors(data_shape[None], truth_px, rig.left, standoff_m)[after]))
    return MocapRow(Path(path).stem, pose, sigma, tuple(summarize(runs[m]) for m in METHODS),
                    float(np.median(floor[after])),
                    dict(zip(SHAPE_DIMENSIONS, rel.tolist(), strict=True)),
                    bound, unavailable_s(runs["tracker"]),
                    {k: int(runs["tracker"].counters.get(k, 0)) for k in TRACK_EVENTS},
                    dict(zip(SHAPE_DIMENSIONS, rel_median.tolist(), strict=True)),
                    dict(zip(SHAPE_DIMENSIONS, rel_data.tolist(), strict=True)))  # fmt: skip


def _scored(rows: list[MocapRow], field_name: str) -> np.ndarray:
    """The rows' relative errors ``field_name`` of :data:`SCORED_DIMENSIONS` (N, 3); NaN where missing."""
    return np.array([[getattr(r, field_name).get(k, np.nan) for k in SCORED_DIMENSIONS] for r in rows],
                    dtype=np.float64).reshape(len(rows), len(SCORED_DIMENSIONS))  # fmt: skip


def mocap_verdicts(rows: list[MocapRow]) -> list[dict]:
    """Issue 11's counts per noise level of ``rows``: runs whose tracker is within the factor
    (1.5 at 2 px and below, else 2) of the rigid floor, whose data-only shape is, whose tracker
    is within it of max(floor, data); runs where the per-frame method's error is 10 or more times
    the tracker's (and the median of that ratio); runs whose learned :data:`SCORED_DIMENSIONS`
    are all within 5 % (2 px and below) or 10 % of the take's, at the last estimate and as the
    median over the run; runs whose data-only shape has them all within; runs whose median is
    within on every dimension the data-only shape gets within; runs with the tracker available
    99 % of the time or more. A NaN (no estimate, no shape) counts as not within."""
    out = []
    for sigma in sorted({r.sigma_px for r in rows}):
        mine = [r for r in rows if r.sigma_px == sigma]
        factor, tol = (1.5, 0.05) if sigma <= 2.0 else (2.0, 0.10)
        trk = np.array([r.summaries[0].err_median_px for r in mine])
        floor = np.array([r.floor_median_px for r in mine])
        data = np.array([r.data_bound_median_px for r in mine])
        per_frame = np.array([next((x.err_median_px for x in r.summaries if x.method == "per-frame"), np.nan)
                              for r in mine])  # fmt: skip
        shape, median, data_shape = (_scored(mine, name) for name in ("shape_rel_err", "shape_median_rel_err",
                                                                        "data_shape_rel_err"))  # fmt: skip
        shown = np.abs(data_shape) <= tol  # the dimensions the data alone get right
        out.append({
            "sigma_px": sigma, "runs": len(mine), "factor": factor, "shape_tol": tol,
            "within_floor": int(np.sum(trk <= factor * floor)),
            "data_within_floor": int(np.sum(data <= factor * floor)),
            "within_bound": int(np.sum(trk <= factor * np.fmax(floor, data))),
            "per_frame_10x": int(np.sum(per_frame >= 10.0 * trk)),
            "shape_within": int(np.sum(np.all(np.abs(shape) <= tol, axis=1))),
            "shape_median_within": int(np.sum(np.all(np.abs(median) <= tol, axis=1))),
            "data_shape_within": int(np.sum(np.all(shown, axis=1))),
            "shape_median_within_shown": int(np.sum(np.all((np.abs(median) <= tol) | ~shown, axis=1))),
            "available_99": int(sum(r.summaries[0].availability >= 0.99 for r in mine)),
            "median_trk_over_floor": float(np.median(trk / floor)),
            "median_per_frame_over_trk": float(np.median(per_frame / trk)),
        })  # fmt: skip
    return out


def bench_mocap(rig: StereoRig, takes, poses=("upright_facing", "upright_away", "inverted_facing", "side_on",
                                              "prone_facing"), sigmas_px=(2.0, 10.0), seed: int = 1,
                standoff_m: float = 2.0, duration_s: float = 30.0, scheduler: str | None = SERIAL,
                workers: int | None = None, progress=None) -> list[MocapRow]:  # fmt: skip
    """Every take (BVH paths) x pose x noise level through :func:`f2f_track.sim.mocap.mocap_scenario`,
    the cells on ``scheduler`` (:func:`f2f_track.app.parallel.run_tasks`), rows in this order."""
    cells = [(rig, path, pose, sigma, seed, standoff_m, duration_s) for path in takes for pose in poses
             for sigma in sigmas_px]  # fmt: skip
    names = [f"{Path(c[1]).stem} {c[2]} {c[3]:g} px" for c in cells]
    return run_tasks(mocap_row, cells, names, scheduler, workers, progress)
