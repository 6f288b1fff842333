"""Side-by-side evaluation of the methods on frames with ground truth.

Metrics per frame: the paper's summed setpoint error (px), the body frame's orientation error
(deg) and position error (m), the method's status, and its update latency. Summaries count only
frames after ``settle_s`` (the first second by default).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from f2f_track.baselines.methods import METHODS, make_method, rejected_count
from f2f_track.geometry.rig import StereoRig
from f2f_track.metrics import rotation_error_deg, summed_setpoint_error_px
from f2f_track.sim.scenarios import Scenario

__all__ = ["METHODS", "FrameMetrics", "Summary", "evaluate", "make_method", "run_method", "summarize",
           "rigid_floor_errors", "unavailable_s", "AVAILABLE_STATUSES"]

AVAILABLE_STATUSES = ("tracking", "coasting")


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
    rejected: int = 0  # frames the method refused (bad input), each logged with its reason
    estimates: tuple | None = None  # the Estimate (or None) of every frame, when asked for
    batch: FrameMetrics | None = None  # the tracker's offline (batch) solution of the same frames
    counters: dict = field(default_factory=dict)  # the method's own event counts (the tracker's ``stats``)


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
    rejected: int = 0
    frames_per_s: float = float("nan")


def run_method(method: str, scenario: Scenario, standoff_m: float = 2.0, sigma_px: float = 10.0, batch: bool = False,
               keep_estimates: bool = False, **config) -> FrameMetrics:  # fmt: skip
    """Run one method over all frames of ``scenario`` and score it against the ground truth.

    ``sigma_px`` is the detector noise the tracker and the Kalman filter assume; ``batch``
    (tracker only) also re-solves the whole scenario offline and scores that.
    """
    return evaluate(method, scenario.rig, scenario.t_s, scenario.left, scenario.right,
                    scenario.true_setpoint_px(standoff_m), scenario.body2cam, standoff_m, sigma_px, batch,
                    keep_estimates, **config)  # fmt: skip


def evaluate(method: str, rig: StereoRig, t_s, left, right, truth_px=None, truth_body2cam=None,
             standoff_m: float = 2.0, sigma_px: float = 10.0, batch: bool = False, keep_estimates: bool = False,
             progress=None, **config) -> FrameMetrics:  # fmt: skip
    """Run one method over frames and score each against a true setpoint.

    Parameters
    ----------
    t_s, left, right : array_like, shapes (N,), (N, 6, 3), (N, 6, 3)
        The frames, as :meth:`Tracker.update` takes them.
    truth_px : array_like, shape (N, 6, 2) or (6, 2), optional
        The true setpoint of each frame (or one for all, e.g. labelled by hand), raw left pixels.
    truth_body2cam : array_like, shape (N, 4, 4), optional
        The true body frame; without it the orientation and position errors are NaN.
    progress : callable, optional
        Called with the number of frames done every 500 frames.
    """
    if batch:
        config["keep_history"] = True
    model = make_method(method, rig, standoff_m, sigma_px, **config)
    n = len(t_s)
    truth = None if truth_px is None else np.broadcast_to(np.asarray(truth_px, dtype=np.float64), (n, 6, 2))
    err, rot, pos, lat = (np.full(n, np.nan) for _ in range(4))
    status = np.full(n, "none", dtype=object)
    estimates = [None] * n if keep_estimates else None
    for j in range(n):
        t0 = time.perf_counter()
        est = model.update(t_s[j], left[j], right[j])
        lat[j] = time.perf_counter() - t0
        if progress is not None and j % 500 == 0:
            progress(j)
        if est is None:
            continue
        if estimates is not None:
            estimates[j] = est
        status[j] = est.status
        _score(est, j, truth, truth_body2cam, err, rot, pos)
    rejected = rejected_count(model)
    t_s = np.asarray(t_s, dtype=np.float64)
    offline = _batch(model, method, t_s, status, truth, truth_body2cam, keep_estimates) if batch else None
    return FrameMetrics(method, t_s, err, rot, pos, status, lat, rejected,
                        None if estimates is None else tuple(estimates), offline,
                        dict(getattr(model, "stats", {})))  # fmt: skip


def _score(est, j: int, truth, truth_body2cam, err, rot, pos) -> None:
    """Frame j's summed setpoint error and body-frame errors into the arrays, where truth exists."""
    if truth is not None:
        err[j] = summed_setpoint_error_px(est.setpoint_px, truth[j])
    if truth_body2cam is not None:
        rot[j] = rotation_error_deg(est.body2cam[:3, :3], truth_body2cam[j][:3, :3])
        pos[j] = float(np.linalg.norm(est.body2cam[:3, 3] - truth_body2cam[j][:3, 3]))


def _batch(model, method, t_s, status, truth, truth_body2cam, keep_estimates) -> FrameMetrics:
    """Score ``model.smooth()``: the frames it re-solved, its latency the batch time per frame."""
    n = t_s.size
    t0 = time.perf_counter()
    smoothed = model.smooth()
    per_frame_s = (time.perf_counter() - t0) / max(len(smoothed), 1)
    err, rot, pos = (np.full(n, np.nan) for _ in range(3))
    estimates = [None] * n
    index = {float(t): j for j, t in enumerate(t_s)}
    for est in smoothed:
        j = index[est.t_s]
        estimates[j] = est
        _score(est, j, truth, truth_body2cam, err, rot, pos)
    return FrameMetrics(f"{method} (batch)", t_s, err, rot, pos, status.copy(), np.full(len(smoothed), per_frame_s),
                        estimates=tuple(estimates) if keep_estimates else None)  # fmt: skip


def _settled(m: FrameMetrics, settle_s: float) -> np.ndarray:
    """The frames ``settle_s`` or more after the first (N,) bool."""
    return (m.t_s - m.t_s[0]) >= settle_s if m.t_s.size else np.zeros(0, bool)


def summarize(m: FrameMetrics, settle_s: float = 1.0) -> Summary:
    """Statistics over frames ``settle_s`` after the first (a log's clock may start anywhere: a
    bag's is seconds since 1970); availability = tracking or coasting."""
    after = _settled(m, settle_s)
    avail = np.isin(m.status[after], AVAILABLE_STATUSES)
    e = m.setpoint_err_px[after]
    e = e[np.isfinite(e)]
    stat = lambda f, a: float(f(a)) if a.size else float("nan")  # noqa: E731
    return Summary(
        m.method, int(after.sum()), float(avail.mean()) if after.any() else float("nan"),
        stat(np.mean, e), stat(np.std, e), stat(np.median, e),
        stat(np.median, m.rot_err_deg[after][np.isfinite(m.rot_err_deg[after])]),
        stat(np.median, m.pos_err_m[after][np.isfinite(m.pos_err_m[after])]),
        stat(np.median, m.latency_s) * 1e3, stat(lambda a: np.percentile(a, 99), m.latency_s) * 1e3,
        m.rejected, float(m.latency_s.size / m.latency_s.sum()) if m.latency_s.size else float("nan"),
    )  # fmt: skip


def unavailable_s(m: FrameMetrics, settle_s: float = 1.0) -> dict[str, float]:
    """Where the frames that :func:`summarize` counts as unavailable went: seconds (frames times
    the median frame interval) in each other status (``"initializing"``, ``"lost"``; ``"none"``:
    no estimate at all), over the same frames, the statuses that occur only."""
    if m.t_s.size < 2:
        return {}
    after = _settled(m, settle_s)
    dt = float(np.median(np.diff(m.t_s)))
    names, counts = np.unique(m.status[after][~np.isin(m.status[after], AVAILABLE_STATUSES)].astype(str),
                              return_counts=True)  # fmt: skip
    return {str(n): float(c) * dt for n, c in zip(names, counts, strict=True)}


def rigid_floor_errors(shape_body, truth_px, camera, standoff_m: float = 2.0, anchor: str = "centroid") -> np.ndarray:
    """The summed setpoint error (N,) of the best fixed shape: the setpoint of the mean body-frame
    shape of ``shape_body`` (N, 6, 3) against each frame's true setpoint ``truth_px`` (N, 6, 2).

    A method that learns one shape for a diver whose body moves (articulation, a head that turns)
    cannot beat this floor on average; how far above it a method sits is its own share of the
    error.
    """
    from f2f_track.ibvs.setpoint import setpoint

    mean_px = setpoint(np.asarray(shape_body, dtype=np.float64).mean(axis=0), camera, standoff_m, anchor).px
    truth_px = np.asarray(truth_px, dtype=np.float64)
    return np.array([summed_setpoint_error_px(mean_px, t) for t in truth_px])
