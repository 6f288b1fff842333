"""Replay a logged dive through the methods side by side and score them.

Against the log's ground truth when it has one (simulated logs), otherwise against a reference
setpoint (6, 2) given by the caller: the paper labelled its baselines by hand. A log with
neither (a real dive) is reported with what can be known without truth
(:class:`UnlabelledStats`: availability, time per status, setpoint jitter, the IBVS twist,
latency). Every frame a method refuses is counted in its ``rejected``; none is dropped silently.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from f2f_track.app.evaluation import METHODS, FrameMetrics, Summary, evaluate, rigid_floor_errors, summarize
from f2f_track.errors import LogFormatError
from f2f_track.geometry.rig import StereoRig
from f2f_track.io.log import Log
from f2f_track.io.outputs import atomic_text
from f2f_track.io.tum import write_tum
from f2f_track.keypoints import KEYPOINTS

__all__ = ["ReplayReport", "UnlabelledStats", "unlabelled_stats", "replay", "read_reference", "write_outputs",
           "log_paths", "replay_file", "merged_json", "TIMING_FIELDS"]

NO_TRUTH = "nothing (no ground truth)"
#: Wall-clock figures: they differ from run to run and between serial and parallel runs.
TIMING_FIELDS = ("latency_median_ms", "latency_p99_ms", "frames_per_s", "latency_ms_median", "latency_ms_p99")


@dataclass(frozen=True)
class UnlabelledStats:
    """What a run shows without ground truth, over frames after the settling time.

    ``availability``: tracking or coasting; ``seconds_per_status``; ``jitter_px_median`` /
    ``_p95``: the summed change of the setpoint between consecutive estimates (six keypoints,
    raw left pixels: a steady setpoint for a hovering diver is near 0); ``speed_m_per_s_*`` and
    ``rate_rad_per_s_*``: the norm of the IBVS twist's linear and angular parts (the plain law of
    :func:`f2f_track.ibvs.ibvs_command`, gain 0.5, for every method alike), median and p95;
    ``latency_ms_median`` / ``_p99``; ``twist_undefined_frames``: estimates with a keypoint at or
    behind the camera, where IBVS is undefined (counted, left out of the twist)."""

    availability: float
    seconds_per_status: dict
    jitter_px_median: float
    jitter_px_p95: float
    speed_m_per_s_median: float
    speed_m_per_s_p95: float
    rate_rad_per_s_median: float
    rate_rad_per_s_p95: float
    latency_ms_median: float
    latency_ms_p99: float
    twist_undefined_frames: int = 0  # estimates with a feature at or behind the camera: no IBVS step


def unlabelled_stats(m: FrameMetrics, rig: StereoRig, settle_s: float = 1.0) -> UnlabelledStats:
    """:class:`UnlabelledStats` of one method's run (needs its estimates)."""
    from f2f_track.ibvs import ibvs_command

    t0 = m.t_s[0] if m.t_s.size else 0.0
    after = (m.t_s - t0) >= settle_s
    dt = np.diff(np.r_[m.t_s, m.t_s[-1] + (np.median(np.diff(m.t_s)) if m.t_s.size > 1 else 0.0)])
    seconds = {st: float(dt[after & (m.status == st)].sum()) for st in np.unique(m.status[after])}
    ests = [(j, e) for j, e in enumerate(m.estimates or ()) if e is not None and after[j] and e.status != "lost"]
    jitter = [float(np.linalg.norm(b.setpoint_px - a.setpoint_px, axis=1).sum())
              for (i, a), (j, b) in zip(ests, ests[1:], strict=False) if j == i + 1]  # fmt: skip
    twists, undefined = [], 0
    for _, e in ests:
        try:
            twists.append(ibvs_command(e, rig.left).twist)
        except ValueError:  # a feature behind the camera (a per-frame estimate gone wrong): no IBVS step
            undefined += 1
    twists = np.array(twists).reshape(-1, 6)
    v, w = np.linalg.norm(twists[:, :3], axis=1), np.linalg.norm(twists[:, 3:], axis=1)
    stat = lambda a, q: float(np.percentile(a, q)) if len(a) else float("nan")  # noqa: E731
    lat = m.latency_s * 1e3
    return UnlabelledStats(
        float(np.isin(m.status[after], ("tracking", "coasting")).mean()) if after.any() else float("nan"), seconds,
        stat(jitter, 50), stat(jitter, 95), stat(v, 50), stat(v, 95), stat(w, 50), stat(w, 95), stat(lat, 50),
        stat(lat, 99), undefined,
    )  # fmt: skip


@dataclass(frozen=True)
class ReplayReport:
    """What :func:`replay` measured; ``metrics``/``summaries`` keyed by method, in run order
    (``"tracker (batch)"`` after ``"tracker"`` when the batch solution was computed)."""

    source: str
    frames: int
    duration_s: float
    against: str  # "ground truth" or "reference setpoint"
    standoff_m: float
    sigma_px: float
    settle_s: float
    metrics: dict[str, FrameMetrics]
    summaries: dict[str, Summary]
    reference_px: np.ndarray | None = None
    floor_median_px: float = float("nan")  # the log's rigid floor (ground truth only), after settle_s
    unlabelled: dict | None = None  # method -> UnlabelledStats

    @property
    def scored(self) -> bool:
        """Against ground truth or a reference (else only :attr:`unlabelled` says anything)."""
        return self.against != NO_TRUTH

    def to_json(self, timing: bool = True) -> dict:
        """Summaries and per-frame series as plain JSON types (NaN as null); without ``timing``
        no wall-clock figure (latencies, frames per second): what must be the same on every run."""
        clean = lambda a: [None if not np.isfinite(x) else round(float(x), 6) for x in a]  # noqa: E731
        out = {"source": self.source, "frames": self.frames, "duration_s": self.duration_s, "against": self.against,
               "standoff_m": self.standoff_m, "sigma_px": self.sigma_px, "settle_s": self.settle_s,
               "rigid_floor_median_px": None if not np.isfinite(self.floor_median_px) else self.floor_median_px,
               "metric": "summed setpoint error: sum over the six keypoints of the pixel distance to the true "
                         "setpoint (raw left-image pixels)", "methods": {}}  # fmt: skip
        for name, s in self.summaries.items():
            m = self.metrics[name]
            summary = {k: (None if isinstance(v, float) and not np.isfinite(v) else v) for k, v in vars(s).items()
                       if timing or k not in TIMING_FIELDS}  # fmt: skip
            series = {"t_s": clean(m.t_s), "setpoint_err_px": clean(m.setpoint_err_px),
                      "rot_err_deg": clean(m.rot_err_deg), "pos_err_m": clean(m.pos_err_m),
                      "status": list(m.status)}  # fmt: skip
            if timing:
                series["latency_ms"] = clean(m.latency_s * 1e3)
            out["methods"][name] = {"summary": summary, **series}
            if self.unlabelled and name in self.unlabelled:
                u = {k: v for k, v in vars(self.unlabelled[name]).items() if timing or k not in TIMING_FIELDS}
                out["methods"][name]["unlabelled"] = {k: (None if isinstance(v, float) and not np.isfinite(v) else v)
                                                      for k, v in u.items()}  # fmt: skip
        return out

    def timing_json(self) -> dict:
        """The wall-clock figures :meth:`to_json` leaves out without ``timing``, per method."""
        nan_null = lambda v: None if isinstance(v, float) and not np.isfinite(v) else v  # noqa: E731
        out = {}
        for name, s in self.summaries.items():
            out[name] = {k: nan_null(v) for k, v in vars(s).items() if k in TIMING_FIELDS}
            if self.unlabelled and name in self.unlabelled:
                out[name].update({k: nan_null(v) for k, v in vars(self.unlabelled[name]).items() if k in TIMING_FIELDS})
        return out


def read_reference(path) -> np.ndarray:
    """A hand-labelled setpoint: six lines ``u_px v_px`` in :data:`KEYPOINTS` order (``#``
    comments allowed). LogFormatError names the line when malformed."""
    path = Path(path)
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise LogFormatError(f"{path}: cannot read ({exc})") from None
    rows = []
    for n, line in enumerate(lines, start=1):
        text = line.split("#", 1)[0].split()
        if not text:
            continue
        try:
            row = [float(x) for x in text]
        except ValueError:
            raise LogFormatError(f"{path}: line {n}: non-numeric value in {line.strip()!r}") from None
        if len(row) != 2 or not np.isfinite(row).all():
            raise LogFormatError(f"{path}: line {n}: expected two finite numbers u_px v_px")
        rows.append(row)
    if len(rows) != len(KEYPOINTS):
        raise LogFormatError(f"{path}: {len(rows)} setpoint rows, expected {len(KEYPOINTS)} ({', '.join(KEYPOINTS)})")
    return np.array(rows)


def replay(log: Log, rig: StereoRig, methods=METHODS, standoff_m: float = 2.0, sigma_px: float = 10.0,
           reference_px=None, settle_s: float = 1.0, batch: bool = True, progress=None) -> ReplayReport:  # fmt: skip
    """Run each method over the log's frames and score them.

    Parameters
    ----------
    log : Log
    rig : StereoRig
        The calibration the keypoints were detected in (raw pixels).
    reference_px : array_like, shape (6, 2), optional
        The setpoint to score against when the log has no ground truth.
    batch : bool
        Also re-solve the whole log offline with the tracker (``Tracker.smooth``), reported as
        ``"tracker (batch)"``: the best the model can do with every frame, and its speed.
    progress : callable, optional
        ``progress(method, frames_done, frames_total)``.

    Without ground truth or a reference the errors are NaN and the report's ``against`` is
    :data:`NO_TRUTH`; :attr:`ReplayReport.unlabelled` holds what can be known either way.

    Raises
    ------
    LogFormatError
        The log has no frames.
    """
    if len(log) == 0:
        raise LogFormatError(f"{log.source}: no frames to replay")
    if log.has_truth:
        truth, against = log.true_setpoint_px(rig, standoff_m), "ground truth"
    elif reference_px is not None:
        truth, against = np.asarray(reference_px, dtype=np.float64).reshape(len(KEYPOINTS), 2), "reference setpoint"
    else:
        truth, against = None, NO_TRUTH
    metrics, summaries = {}, {}
    for method in methods:
        tick = None if progress is None else (lambda j, m=method: progress(m, j, len(log)))
        m = evaluate(method, rig, log.t_s, log.left, log.right, truth, log.body2cam, standoff_m, sigma_px,
                     batch=batch and method == "tracker", keep_estimates=True, progress=tick)  # fmt: skip
        metrics[method], summaries[method] = m, summarize(m, settle_s)
        if m.batch is not None:
            metrics[m.batch.method], summaries[m.batch.method] = m.batch, summarize(m.batch, settle_s)
    floor = float("nan")
    if log.has_truth and log.shape_body is not None:
        e = rigid_floor_errors(log.shape_body, truth, rig.left, standoff_m)[log.t_s - log.t_s[0] >= settle_s]
        floor = float(np.median(e)) if e.size else floor
    unlabelled = {name: unlabelled_stats(m, rig, settle_s) for name, m in metrics.items() if m.estimates}
    return ReplayReport(log.source or "log", len(log), float(log.t_s[-1] - log.t_s[0]), against, standoff_m, sigma_px,
                        settle_s, metrics, summaries, None if log.has_truth else truth, floor, unlabelled)  # fmt: skip


REPLAY_FIGURES = ("setpoints.png", "error.png", "status.png")


def output_names(methods, plots: bool = True) -> list[str]:
    """The files :func:`write_outputs` may write for these methods (the batch's with the tracker;
    ``error.png`` only where there is something to score against)."""
    names = ["metrics.json"] + [f"{m}.tum" for m in methods] + (["tracker_batch.tum"] if "tracker" in methods else [])
    return names + (list(REPLAY_FIGURES) if plots else [])


def write_outputs(report: ReplayReport, log: Log, rig: StereoRig, out_dir, plots: bool = True) -> list[Path]:
    """``metrics.json``, one TUM trajectory per method (``<method>.tum``, body2cam) and, with
    ``plots``, the PNG figures of :mod:`f2f_track.app.plots`. Returns the paths written."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = [out / "metrics.json"]
    atomic_text(written[0], json.dumps(report.to_json(), indent=1))
    for name, m in report.metrics.items():
        T = np.full((m.t_s.size, 4, 4), np.nan)
        for j, est in enumerate(m.estimates or ()):
            if est is not None and est.status != "lost":
                T[j] = est.body2cam
        path = out / f"{name.replace(' (batch)', '_batch')}.tum"
        write_tum(path, m.t_s, T, comment=f"f2f_track {name} on {report.source}")
        written.append(path)
    if plots:
        from f2f_track.app import plots as P

        written += P.replay_figures(report, log, rig, out, error=report.scored)
    return written


def log_paths(spec) -> list[Path]:
    """The logs of ``spec``: a folder (its ``*.jsonl``, sorted), a glob pattern (sorted matches) or
    one file. Raises LogFormatError when nothing matches or two logs would share an output folder
    (the same file name in two folders)."""
    text = str(spec)
    path = Path(text)
    if path.is_dir():
        paths = sorted(p for p in path.glob("*.jsonl") if p.is_file())
    elif any(c in text for c in "*?["):
        import glob

        paths = sorted(Path(p) for p in glob.glob(text, recursive=True) if Path(p).is_file())
    else:
        paths = [path]
    if not paths:
        raise LogFormatError(f"{text}: no logs (a folder of .jsonl files, a glob pattern, or a log)")
    stems: dict[str, Path] = {}
    for p in paths:
        if p.stem in stems:
            raise LogFormatError(f"{p} and {stems[p.stem]}: two logs named {p.stem!r}; their outputs would collide")
        stems[p.stem] = p
    return paths


def replay_file(path, rig_paths, methods, standoff_m: float, sigma_px: float, out_dir=None,
                plots: bool = False) -> ReplayReport:  # fmt: skip
    """Read the log at ``path``, replay it (:func:`replay`) on ``rig_paths`` (``load_rig``
    arguments) or the log's own rig, write its outputs into ``out_dir`` if given, and return the
    report without the per-frame estimates (small enough to send between processes). The task
    of a parallel replay: everything it needs is in its arguments."""
    from dataclasses import replace

    from f2f_track.io import load_rig
    from f2f_track.io.log import read_log

    log = read_log(path)
    if rig_paths is None and log.rig is None:
        raise LogFormatError(f"{path}: the log carries no rig; give --rig")
    rig = load_rig(*rig_paths) if rig_paths is not None else log.rig
    report = replay(log, rig, methods, standoff_m, sigma_px)
    if out_dir is not None:
        write_outputs(report, log, rig, out_dir, plots=plots)
    return replace(report, metrics={k: replace(m, estimates=None, batch=None) for k, m in report.metrics.items()})


def merged_json(reports) -> dict:
    """Many logs' reports as one document: ``logs`` (each :meth:`ReplayReport.to_json` without
    timing: the same for a serial and a parallel run) and ``timing`` (log -> method -> figures)."""
    return {"logs": [r.to_json(timing=False) for r in reports],
            "timing": {r.source: r.timing_json() for r in reports}}  # fmt: skip
