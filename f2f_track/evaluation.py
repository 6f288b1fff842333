"""Side-by-side evaluation of the methods on frames with ground truth.

Metrics per frame: the paper's summed setpoint error (px), the body frame's orientation error
(deg) and position error (m), the method's status, and its update latency. Summaries count only
frames after ``settle_s`` (the first second by default).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from f2f_track.kalman import KalmanBaseline
from f2f_track.metrics import rotation_error_deg, summed_setpoint_error_px
from f2f_track.per_frame import per_frame_setpoint
from f2f_track.sim.scenarios import Scenario
from f2f_track.tracker import Tracker

__all__ = ["METHODS", "FrameMetrics", "Summary", "run_method", "summarize"]

METHODS = ("tracker", "kalman", "per-frame")


@dataclass(frozen=True)
class FrameMetrics:
    """Per-frame arrays (N,); NaN where the method gave no estimate."""

    method: str
    t_s: np.ndarray
    setpoint_err_px: np.ndarray
    rot_err_deg: np.ndarray
    pos_err_m: np.ndarray
    status: np.ndarray
    latency_s: np.ndarray
    batch_setpoint_err_px: np.ndarray | None = None


@dataclass(frozen=True)
class Summary:
    method: str
    frames: int
    availability: float
    err_mean_px: float
    err_std_px: float
    err_median_px: float
    rot_median_deg: float
    pos_median_m: float
    latency_median_ms: float
    latency_p99_ms: float


class _PerFrame:
    def __init__(self, rig, standoff_m):
        self.rig, self.standoff_m = rig, standoff_m

    def update(self, t_s, left, right):
        return per_frame_setpoint(self.rig, left, right, self.standoff_m, t_s=t_s)


def _make(method: str, scenario: Scenario, standoff_m: float, sigma_px: float, **config):
    if method == "tracker":
        return Tracker(scenario.rig, standoff_m=standoff_m, sigma_px=sigma_px, **config)
    if method == "kalman":
        return KalmanBaseline(scenario.rig, standoff_m=standoff_m, sigma_px=sigma_px)
    if method == "per-frame":
        return _PerFrame(scenario.rig, standoff_m)
    raise ValueError(f"method must be one of {METHODS}, got {method!r}")


def run_method(method: str, scenario: Scenario, standoff_m: float = 2.0, sigma_px: float = 10.0, batch: bool = False,
               **config) -> FrameMetrics:  # fmt: skip
    """Run one method over all frames of ``scenario`` and score it against the ground truth.

    ``sigma_px`` is the detector noise the tracker and the Kalman filter assume; ``batch``
    (tracker only) also re-solves the whole scenario offline and scores that.
    """
    if batch:
        config["keep_history"] = True
    est_model = _make(method, scenario, standoff_m, sigma_px, **config)
    truth = scenario.true_setpoint_px(standoff_m)
    n = scenario.t_s.size
    err, rot, pos, lat = (np.full(n, np.nan) for _ in range(4))
    status = np.full(n, "none", dtype=object)
    for j in range(n):
        t0 = time.perf_counter()
        est = est_model.update(scenario.t_s[j], scenario.left[j], scenario.right[j])
        lat[j] = time.perf_counter() - t0
        if est is None:
            continue
        status[j] = est.status
        err[j] = summed_setpoint_error_px(est.setpoint_px, truth[j])
        rot[j] = rotation_error_deg(est.body2cam[:3, :3], scenario.body2cam[j, :3, :3])
        pos[j] = float(np.linalg.norm(est.body2cam[:3, 3] - scenario.body2cam[j, :3, 3]))
    batch_err = None
    if batch:
        batch_err = np.full(n, np.nan)
        index = {t: j for j, t in enumerate(scenario.t_s)}
        for est in est_model.smooth():
            j = index[est.t_s]
            batch_err[j] = summed_setpoint_error_px(est.setpoint_px, truth[j])
    return FrameMetrics(method, scenario.t_s, err, rot, pos, status, lat, batch_err)


def summarize(m: FrameMetrics, settle_s: float = 1.0) -> Summary:
    """Statistics over frames after ``settle_s``; availability = tracking or coasting."""
    after = m.t_s >= settle_s
    avail = np.isin(m.status[after], ("tracking", "coasting"))
    e = m.setpoint_err_px[after]
    e = e[np.isfinite(e)]
    stat = lambda f, a: float(f(a)) if a.size else float("nan")  # noqa: E731
    return Summary(
        m.method, int(after.sum()), float(avail.mean()) if after.any() else float("nan"),
        stat(np.mean, e), stat(np.std, e), stat(np.median, e),
        stat(np.median, m.rot_err_deg[after][np.isfinite(m.rot_err_deg[after])]),
        stat(np.median, m.pos_err_m[after][np.isfinite(m.pos_err_m[after])]),
        float(np.median(m.latency_s) * 1e3), float(np.percentile(m.latency_s, 99) * 1e3),
    )  # fmt: skip
