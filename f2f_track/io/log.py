"""The f2f_track log: logged stereo keypoint frames, one JSON object a line.

Line 1 is the header, every further line one frame::

    {"format": "f2f_track-log", "version": 1, "keypoints": [...six names...],
     "rig": {...} or null, "meta": {...}}
    {"frame": 0, "t_s": 0.0, "left": [[u_px, v_px, likelihood] or null, ...six...],
     "right": [...], "images": {"left": "...", "right": "..."}, "truth": {...}}

- ``left``/``right``: one row per keypoint in :data:`~f2f_track.keypoints.KEYPOINTS` order,
  raw (distorted) pixels of that image, origin at the top-left pixel's centre; ``null`` for a
  keypoint the detector did not report. Likelihoods are kept even below the cut-off.
- ``images`` (optional): paths of the two images, relative to the log's folder or absolute.
- ``truth`` (optional, simulated logs): ``body2cam`` (4x4, row-major nested lists, metres) and
  ``shape_body`` (6x3, metres), the true published body frame and shape of that frame.
- ``estimate`` (optional, written by ``f2f-track track``): the tracker's output of that frame,
  ``null`` where it had none: ``status``, ``body2cam`` (4x4), ``covariance`` (6x6 of ``body2cam``
  in the body frame's tangent, rotation first (rad), then translation (m); ``null`` where none),
  ``shape_body`` (6x3, m), ``setpoint_px`` (6x2), ``setpoint_norm`` (6x2), ``setpoint_depth_m``
  (6), ``features_px`` (6x2), ``depth_m`` (6), ``flags``, ``orientation_ambiguous``, and
  ``ibvs``: ``error`` (12, s - s* in normalised coordinates, u then v per keypoint) and
  ``twist`` (6, ``vx vy vz`` m/s and ``wx wy wz`` rad/s of the left camera), ``null`` where the
  IBVS step is undefined.
- ``rig`` (optional): ``left``/``right`` cameras (``K`` 3x3, ``D``, ``size`` [w, h], ``model``)
  and ``R`` (3x3), ``T`` (3, m) of ``camL2camR``; the calibration the log was recorded with.
- ``frame`` counts from 0 without gaps; ``t_s`` is seconds and strictly increasing.
- The writer rounds pixels and likelihoods to 1e-4 and ground truth to 1e-9 (``PX_DECIMALS``,
  ``TRUTH_DECIMALS``); timestamps are written exactly.

JSON Lines because a robot appends a frame a line while it runs (a crash loses one line, not
the file), any language reads it, and an error can name its line. JSON has no NaN: a missing
detection is ``null``. See docs/conventions.md and docs/log_format.md.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np

from f2f_track.errors import CalibrationError, LogFormatError
from f2f_track.geometry.camera import Camera, numbers
from f2f_track.geometry.rig import StereoRig
from f2f_track.ibvs.setpoint import setpoint
from f2f_track.io.outputs import AtomicTarget, CommitOnSuccess
from f2f_track.keypoints import KEYPOINTS, N_KEYPOINTS

__all__ = [
    "FORMAT",
    "VERSION",
    "PX_DECIMALS",
    "TRUTH_DECIMALS",
    "Log",
    "LoggedCommand",
    "LogWriter",
    "read_log",
    "write_log",
    "rig_to_dict",
    "rig_from_dict",
]

FORMAT = "f2f_track-log"
VERSION = 1


class LoggedCommand(NamedTuple):
    """A logged IBVS step: ``twist`` (6,) ``vx vy vz wx wy wz`` and ``error`` (12,) s - s*."""

    twist: np.ndarray
    error: np.ndarray


@dataclass(frozen=True)
class Log:
    """Frames of a log, arrays indexed by frame.

    ``t_s`` (N,) seconds; ``left``/``right`` (N, 6, 3) ``(u_px, v_px, likelihood)`` raw pixels,
    NaN rows where not detected; ``images`` N pairs of paths or None; ``body2cam`` (N, 4, 4) and
    ``shape_body`` (N, 6, 3) ground truth or None; ``rig`` the recording rig or None;
    ``estimates``/``commands`` the logged tracker outputs (see the module) or None.
    """

    t_s: np.ndarray
    left: np.ndarray
    right: np.ndarray
    rig: StereoRig | None = None
    images: tuple[tuple[str, str], ...] | None = None
    body2cam: np.ndarray | None = None
    shape_body: np.ndarray | None = None
    meta: dict = field(default_factory=dict)
    source: str | None = None
    estimates: tuple | None = None  # per frame an Estimate or None, where the log has them
    commands: tuple | None = None  # per frame a LoggedCommand or None

    def __len__(self) -> int:
        return int(self.t_s.size)

    @property
    def has_truth(self) -> bool:
        return self.body2cam is not None

    def true_setpoint_px(self, rig: StereoRig, standoff_m: float, anchor: str = "centroid") -> np.ndarray:
        """The setpoint (N, 6, 2) of each frame's true shape through ``rig``'s left camera."""
        if self.shape_body is None:
            raise LogFormatError(f"{self.source or 'log'}: has no ground truth")
        return np.stack([setpoint(S, rig.left, standoff_m, anchor).px for S in self.shape_body])


# ---- rig as JSON ---------------------------------------------------------------------------


def rig_to_dict(rig: StereoRig) -> dict:
    """The rig as plain lists (the ``rig`` field of the header)."""
    cam = lambda c: {"K": c.K.tolist(), "D": c.D_short.tolist(), "size": list(c.size), "model": c.model}  # noqa: E731
    return {"left": cam(rig.left), "right": cam(rig.right), "R": rig.R.tolist(), "T": rig.T.tolist()}


def rig_from_dict(d: dict, source: str = "log") -> StereoRig:
    """Inverse of :func:`rig_to_dict`; a bad field raises CalibrationError naming ``rig.<field>``."""
    try:
        cams = {}
        for view in ("left", "right"):
            c = d[view]
            cams[view] = Camera(c["K"], c["D"], tuple(c["size"]), c.get("model", "radtan"))
        return StereoRig(cams["left"], cams["right"], d["R"], d["T"])
    except CalibrationError as exc:
        raise CalibrationError(str(exc), source=source, field=f"rig.{exc.field}") from None
    except (KeyError, TypeError, ValueError) as exc:
        raise CalibrationError(f"malformed rig: {exc!r}", source=source, field="rig") from None


# ---- writing ---------------------------------------------------------------------------------


PX_DECIMALS = 4  # pixels and likelihoods are written to 1e-4 (a detector's own precision is ~0.1 px)
TRUTH_DECIMALS = 9  # ground truth to 1e-9 m


def _rows(det: np.ndarray) -> list:
    return [None if np.isnan(r).any() else [round(float(x), PX_DECIMALS) for x in r] for r in det]


class LogWriter(CommitOnSuccess):
    """Append frames to a log file as they come (a context manager). The frames go to a hidden
    temporary file beside ``path`` (:func:`f2f_track.io.outputs.atomic_path`), renamed onto
    ``path`` by :meth:`close` (the context's normal end); an exception or :meth:`abort` drops
    them, and a killed run never leaves a partial log at ``path``.

    Parameters
    ----------
    path : str or Path
    rig : StereoRig, optional
        Stored in the header so the log replays without a separate calibration.
    meta : dict, optional
        Anything JSON-serialisable (scenario name, detector, dive id).

    Examples
    --------
    >>> import tempfile, numpy as np
    >>> path = Path(tempfile.mkdtemp()) / "dive.jsonl"
    >>> with LogWriter(path) as w:
    ...     w.write(0.0, np.full((6, 3), np.nan), np.full((6, 3), np.nan))
    >>> len(read_log(path))
    1
    """

    def __init__(self, path, rig: StereoRig | None = None, meta: dict | None = None):
        self.path = Path(path)
        self._target: AtomicTarget | None = AtomicTarget(self.path)
        self._file = self._target.tmp.open("w", encoding="utf-8")
        self._n = 0
        self._last_t: float | None = None
        header = {"format": FORMAT, "version": VERSION, "keypoints": list(KEYPOINTS),
                  "rig": rig_to_dict(rig) if rig is not None else None, "meta": meta or {}}  # fmt: skip
        self._file.write(json.dumps(header) + "\n")

    def write(self, t_s: float, left, right, images: tuple[str, str] | None = None, body2cam=None,
              shape_body=None, estimate=None, command=None, with_estimate: bool = False) -> None:  # fmt: skip
        """Append one frame; ``left``/``right`` (6, 3) with NaN rows for missing detections;
        ``estimate`` (an :class:`~f2f_track.Estimate`) and ``command`` (an
        :class:`~f2f_track.ibvs.IBVSCommand`), or ``with_estimate`` to write ``null`` for a frame
        without one.

        Raises LogFormatError for a timestamp that is not finite or not after the previous one,
        or arrays of the wrong shape (a writer must not produce a log its reader rejects).
        """
        t_s = float(t_s)
        if not math.isfinite(t_s) or (self._last_t is not None and t_s <= self._last_t):
            raise LogFormatError(f"{self.path}: frame {self._n}: timestamp {t_s} does not increase")
        rec: dict = {"frame": self._n, "t_s": t_s}
        for view, det in (("left", left), ("right", right)):
            det = np.asarray(det, dtype=np.float64)
            if det.shape != (N_KEYPOINTS, 3):
                raise LogFormatError(f"{self.path}: frame {self._n}: {view} has shape {det.shape}, expected (6, 3)")
            rec[view] = _rows(det)
        if images is not None:
            rec["images"] = {"left": str(images[0]), "right": str(images[1])}
        if body2cam is not None:
            rec["truth"] = {
                "body2cam": np.round(np.asarray(body2cam, dtype=np.float64), TRUTH_DECIMALS).tolist(),
                "shape_body": np.round(np.asarray(shape_body, dtype=np.float64), TRUTH_DECIMALS).tolist(),
            }
        if estimate is not None or with_estimate:
            rec["estimate"] = None if estimate is None else _estimate_to_dict(estimate, command)
        self._file.write(json.dumps(rec) + "\n")
        self._n, self._last_t = self._n + 1, t_s

    def close(self) -> None:
        """Finish the log: only now does it appear at ``path`` (replacing any old one)."""
        if self._target is not None:
            self._file.close()
            target, self._target = self._target, None
            target.commit()

    def abort(self) -> None:
        """Drop what was written; ``path`` keeps what it had."""
        if self._target is not None:
            self._file.close()
            target, self._target = self._target, None
            target.discard()



_EST_ARRAYS = {"body2cam": (4, 4), "shape_body": (N_KEYPOINTS, 3), "setpoint_px": (N_KEYPOINTS, 2),
               "setpoint_norm": (N_KEYPOINTS, 2), "setpoint_depth_m": (N_KEYPOINTS,),
               "features_px": (N_KEYPOINTS, 2), "depth_m": (N_KEYPOINTS,)}  # fmt: skip


def _estimate_to_dict(est, command) -> dict:
    r = lambda a: np.round(np.asarray(a, dtype=np.float64), TRUTH_DECIMALS).tolist()  # noqa: E731
    out = {"status": est.status, **{k: r(getattr(est, k)) for k in _EST_ARRAYS},
           "covariance": None if est.covariance is None else np.asarray(est.covariance, dtype=np.float64).tolist(),
           "flags": list(est.flags), "orientation_ambiguous": bool(est.orientation_ambiguous)}  # fmt: skip
    if not all(np.isfinite(v).all() for k, v in out.items() if k in _EST_ARRAYS):
        raise LogFormatError(f"estimate at t={est.t_s}: not finite (the tracker never gives one)")
    out["ibvs"] = None if command is None else {"error": r(command.error), "twist": r(command.twist)}
    return out


def _estimate_from_dict(d, t_s: float, where: str):
    from f2f_track.estimate import STATUSES, Estimate

    if d is None:
        return None, None
    if not isinstance(d, dict) or d.get("status") not in STATUSES:
        raise LogFormatError(f"{where}: estimate: expected an object with a status among {STATUSES}")
    arrays = {k: _array(d[k], shape, f"{where}: estimate.{k}") for k, shape in _EST_ARRAYS.items()}
    cov = None if d.get("covariance") is None else _array(d["covariance"], (6, 6), f"{where}: estimate.covariance")
    flags = d.get("flags", [])
    if not isinstance(flags, list) or not all(isinstance(f, str) for f in flags):
        raise LogFormatError(f"{where}: estimate.flags: expected a list of strings")
    est = Estimate(t_s=t_s, status=d["status"], covariance=cov, flags=tuple(flags),
                   orientation_ambiguous=bool(d.get("orientation_ambiguous", False)), **arrays)  # fmt: skip
    ibvs = d.get("ibvs")
    command = None
    if ibvs is not None:
        command = LoggedCommand(_array(ibvs["twist"], (6,), f"{where}: estimate.ibvs.twist"),
                                _array(ibvs["error"], (2 * N_KEYPOINTS,), f"{where}: estimate.ibvs.error"))  # fmt: skip
    return est, command


def write_log(path, log: Log) -> None:
    """Write a whole :class:`Log` (its ``rig`` and ``meta`` go into the header)."""
    with LogWriter(path, log.rig, log.meta) as w:
        for j in range(len(log)):
            w.write(log.t_s[j], log.left[j], log.right[j], log.images[j] if log.images else None,
                    None if log.body2cam is None else log.body2cam[j],
                    None if log.shape_body is None else log.shape_body[j],
                    None if log.estimates is None else log.estimates[j],
                    None if log.commands is None else log.commands[j], log.estimates is not None)  # fmt: skip


# ---- reading ---------------------------------------------------------------------------------


def _array(value, shape: tuple[int, ...], where: str, nullable_rows: bool = False) -> np.ndarray:
    if nullable_rows and isinstance(value, list):
        value = [[math.nan] * shape[1] if r is None else r for r in value]
    try:
        a = numbers(value)
    except (TypeError, ValueError):
        raise LogFormatError(f"{where}: expected numbers of shape {shape}, got {str(value)[:80]}") from None
    if a.shape != shape:
        raise LogFormatError(f"{where}: expected shape {shape}, got {a.shape}")
    if not nullable_rows and not np.isfinite(a).all():
        raise LogFormatError(f"{where}: not finite")
    return a


def _json(line: str, where: str, what: str):
    """One JSON line; a number beyond Python's 4,300 digits or nesting beyond the recursion limit
    is malformed JSON here, not a ValueError or RecursionError."""
    try:
        return json.loads(line)
    except json.JSONDecodeError as exc:
        raise LogFormatError(f"{where}: {what}not JSON ({exc.msg}; truncated?)") from None
    except (ValueError, RecursionError) as exc:
        raise LogFormatError(f"{where}: {what}not usable JSON ({type(exc).__name__}: {str(exc)[:80]})") from None


def _header(line: str, where: str) -> dict:
    h = _json(line, where, "header is ")
    if not isinstance(h, dict) or h.get("format") != FORMAT:
        raise LogFormatError(f"{where}: not an f2f_track log (expected a header with format {FORMAT!r})")
    if h.get("version") != VERSION:
        raise LogFormatError(f"{where}: version {h.get('version')!r} not supported (this reader reads {VERSION})")
    if h.get("keypoints") != list(KEYPOINTS):
        raise LogFormatError(f"{where}: keypoints {h.get('keypoints')} differ from {list(KEYPOINTS)}")
    if not isinstance(h.get("meta") or {}, dict):
        raise LogFormatError(f"{where}: meta is a {type(h['meta']).__name__}, expected an object")
    return h


def read_log(path) -> Log:
    """Read a log written by :class:`LogWriter` (or by hand, following the module docstring).

    Raises
    ------
    LogFormatError
        Unreadable file, no or a foreign header, a line that is not JSON, a missing field, a
        frame counter with a gap, arrays of the wrong shape or with non-numeric values, a
        likelihood outside [0, 1], a timestamp that does not increase. The message names the
        file and line (and frame).
    CalibrationError
        A malformed ``rig`` in the header (field ``rig.<name>``).
    """
    path = Path(path)
    try:
        # lines end at "\n" only: str.splitlines also splits at U+2028 and the like, which a JSON
        # string may hold unescaped
        lines = [line.removesuffix("\r") for line in path.read_text(encoding="utf-8").split("\n")]
    except (OSError, UnicodeDecodeError) as exc:
        raise LogFormatError(f"{path}: cannot read ({exc})") from None
    if not lines[0].strip():
        raise LogFormatError(f"{path}: empty file, expected a header line")
    h = _header(lines[0], f"{path}:1")
    rig = rig_from_dict(h["rig"], str(path)) if h.get("rig") is not None else None
    t, left, right, images, b2c, shapes, ests, cmds, n_est = [], [], [], [], [], [], [], [], 0
    for n, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        frame = len(t)
        where = f"{path}:{n} (frame {frame})"
        rec = _json(line, where, "")
        try:
            if rec["frame"] != frame:
                raise LogFormatError(f"{where}: frame counter {rec['frame']}, expected {frame}")
            ts = float(rec["t_s"])
            if not math.isfinite(ts) or (t and ts <= t[-1]):
                raise LogFormatError(f"{where}: timestamp {ts} does not increase (previous {t[-1] if t else None})")
            t.append(ts)
            for view, out in (("left", left), ("right", right)):
                det = _array(rec[view], (N_KEYPOINTS, 3), f"{where}: {view}", nullable_rows=True)
                lik = det[:, 2][~np.isnan(det[:, 2])]
                if ((lik < 0) | (lik > 1)).any() or np.isinf(det).any():
                    raise LogFormatError(f"{where}: {view}: infinite value or likelihood outside [0, 1]")
                out.append(det)
            if "images" in rec:
                images.append((str(rec["images"]["left"]), str(rec["images"]["right"])))
            if "truth" in rec:
                b2c.append(_array(rec["truth"]["body2cam"], (4, 4), f"{where}: truth.body2cam"))
                shapes.append(_array(rec["truth"]["shape_body"], (N_KEYPOINTS, 3), f"{where}: truth.shape_body"))
            if "estimate" in rec:
                est, cmd = _estimate_from_dict(rec["estimate"], ts, where)
                n_est += 1
            else:
                est, cmd = None, None
            ests.append(est)
            cmds.append(cmd)
        except (KeyError, TypeError) as exc:
            raise LogFormatError(f"{where}: missing or malformed field {exc}") from None
        except (ValueError, OverflowError) as exc:  # float("abc"), float(10**400) and the like
            raise LogFormatError(f"{where}: {exc}") from None
    for name, got in (("images", images), ("truth", b2c), ("estimate", [None] * n_est)):
        if got and len(got) != len(t):
            raise LogFormatError(f"{path}: {name} in {len(got)} of {len(t)} frames; give it in all or none")
    empty = np.empty((0, N_KEYPOINTS, 3))
    return Log(
        t_s=np.array(t, dtype=np.float64), left=np.array(left) if left else empty,
        right=np.array(right) if right else empty, rig=rig, images=tuple(images) or None,
        body2cam=np.array(b2c) if b2c else None, shape_body=np.array(shapes) if shapes else None,
        meta=dict(h.get("meta") or {}), source=str(path),
        estimates=tuple(ests) if n_est else None, commands=tuple(cmds) if n_est else None,
    )  # fmt: skip
