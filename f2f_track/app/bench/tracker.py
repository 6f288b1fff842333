"""``f2f-track bench tracker``: ``Tracker.update`` latency (median, p99) and resident-memory
growth over a long generated log, the latency of a bare GTSAM fixed-lag graph with six landmarks
and one stereo factor each per frame (the floor), their ratio, and the batch smoother's frames
per second. Tests never assert timings.
"""

from __future__ import annotations

import dataclasses
import gc
import resource
import time
from dataclasses import dataclass
from pathlib import Path

import gtsam
import numpy as np

from f2f_track.geometry.rig import StereoRig
from f2f_track.graph import keys, noise
from f2f_track.sim.detector import DetectorModel
from f2f_track.sim.scenarios import SCENARIOS, make_scenario
from f2f_track.tracker import Tracker

__all__ = ["TrackerBench", "bench_tracker", "floor_latencies_s", "rss_mb"]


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
