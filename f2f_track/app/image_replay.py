"""From stereo images to a log: detect keypoints in both views, track, write the log and overlays.

The frames come from :mod:`f2f_track.io.images` (folders, videos) or :mod:`f2f_track.ros.bag`.
Every frame's images must have the rig's image size. :func:`track_images` runs the detector and
the tracker and writes the log format of :mod:`f2f_track.io.log` (so ``f2f-track replay``
evaluates it), and, on request, overlay PNGs with the keypoints, the setpoint and the status.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable
from pathlib import Path

import cv2
import numpy as np

from f2f_track.errors import ImageError
from f2f_track.estimate import Estimate
from f2f_track.geometry.rig import StereoRig
from f2f_track.io.log import LogWriter
from f2f_track.io.outputs import atomic_image, atomic_path
from f2f_track.io.tum import write_tum
from f2f_track.tracker import Tracker

__all__ = ["track_images", "draw_overlay"]


_DETECTED, _BELOW, _SETPOINT, _FEATURE = (0, 255, 0), (128, 128, 128), (0, 200, 255), (255, 80, 0)
_LEGEND = (("detection", _DETECTED, "cross"), ("below the cut-off", _BELOW, "cross"),
           ("setpoint s*", _SETPOINT, "ring"), ("feature s", _FEATURE, "dot"))  # fmt: skip


def _marks(out: np.ndarray, detections, pcutoff: float) -> None:
    for u, v, lik in detections:
        if np.isfinite(u):
            colour = _DETECTED if lik >= pcutoff else _BELOW
            cv2.drawMarker(out, (int(round(u)), int(round(v))), colour, cv2.MARKER_CROSS, 12, 2)


def draw_overlay(image: np.ndarray, detections: np.ndarray, estimate: Estimate | None, pcutoff: float,
                 right: tuple[np.ndarray, np.ndarray] | None = None) -> np.ndarray:  # fmt: skip
    """The left image with the detections (crosses; grey below the cut-off), the estimate's
    setpoint s* (rings) and features s (dots), the status and a legend; with ``right`` (the
    right image and its detections) both views side by side, the right one with its detections."""
    out = image.copy()
    _marks(out, detections, pcutoff)
    text = "no estimate"
    if estimate is not None:
        for u, v in estimate.setpoint_px:
            cv2.circle(out, (int(round(u)), int(round(v))), 7, _SETPOINT, 2)
        for u, v in estimate.features_px:
            cv2.circle(out, (int(round(u)), int(round(v))), 3, _FEATURE, -1)
        text = f"{estimate.status}  {estimate.body2cam[2, 3]:.2f} m"
    cv2.putText(out, "left  " + text if right is not None else text, (10, 24), cv2.FONT_HERSHEY_SIMPLEX, 0.7,
                (255, 255, 255), 2)  # fmt: skip
    y = out.shape[0] - 10 - 18 * (len(_LEGEND) - 1)
    for n, (name, colour, kind) in enumerate(_LEGEND):
        p = (16, y + 18 * n)
        if kind == "cross":
            cv2.drawMarker(out, p, colour, cv2.MARKER_CROSS, 10, 2)
        else:
            cv2.circle(out, p, 5 if kind == "ring" else 3, colour, 2 if kind == "ring" else -1)
        cv2.putText(out, name, (30, p[1] + 5), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (255, 255, 255), 1)
    if right is None:
        return out
    other = right[0].copy()
    _marks(other, right[1], pcutoff)
    cv2.putText(other, "right", (10, 24), cv2.FONT_HERSHEY_SIMPLEX, 0.7, (255, 255, 255), 2)
    return np.hstack([out, other])


def track_images(frames, rig: StereoRig, detector, log_path, tracker: Tracker | None = None,
                 overlay_dir=None, progress: Callable[[int], None] | None = None, overlay_video=None,
                 video_fps: float = 15.0, tum_path=None, result_bag=None) -> dict:  # fmt: skip
    """Detect, track and log every frame of ``frames`` (an iterable of :class:`StereoFrame`):
    the detections and the tracker's estimate with its IBVS step (the log's ``estimate``,
    docs/log_format.md); ``tum_path``: also the estimated ``body2cam`` as a TUM trajectory;
    ``result_bag`` (a :class:`~f2f_track.ros.bag.ResultBag`): also as ROS 2 messages.

    Overlays (:func:`draw_overlay`) go to ``overlay_dir`` as PNGs and/or to ``overlay_video``
    (Motion-JPEG AVI at ``video_fps``). Returns counts: ``frames``, ``estimates`` and the
    tracker's statuses.

    Raises
    ------
    ImageError
        An image that cannot be read, or whose size differs from the rig's (naming the file).
    """
    tracker = tracker or Tracker(rig)
    overlay = Path(overlay_dir) if overlay_dir is not None else None
    if overlay is not None:
        overlay.mkdir(parents=True, exist_ok=True)
    counts: dict[str, int] = {"frames": 0, "estimates": 0}
    poses: dict[int, np.ndarray] = {}
    stamps: list[float] = []
    with contextlib.ExitStack() as stack:  # closed last-in first-out: the log, the video, its rename
        video = None
        if overlay_video is not None:  # written whole or not at all, as the log
            tmp = stack.enter_context(atomic_path(overlay_video))
            video = cv2.VideoWriter(str(tmp), cv2.VideoWriter_fourcc(*"MJPG"), video_fps,
                                    (2 * rig.size[0], rig.size[1]))  # both views side by side  # fmt: skip
            stack.callback(video.release)
            if not video.isOpened():
                raise ImageError(f"{overlay_video}: cannot write a video there")
        meta = {"source": "images", "detector": getattr(detector, "source", "")}
        log = stack.enter_context(LogWriter(log_path, rig, meta))
        for j, frame in enumerate(frames):
            for img, name in ((frame.left, frame.source[0]), (frame.right, frame.source[1])):
                if (img.shape[1], img.shape[0]) != rig.size:
                    raise ImageError(f"{name}: image size {img.shape[1]}x{img.shape[0]} does not match the rig's "
                                     f"{rig.size[0]}x{rig.size[1]}")  # fmt: skip
            left, right = detector.stereo(frame.left, frame.right)
            est = tracker.update(frame.t_s, left, right)
            command = tracker.ibvs(est)
            log.write(frame.t_s, left, right, images=frame.source, estimate=est, command=command, with_estimate=True)
            if result_bag is not None:
                t_ns = frame.stamp_ns if frame.stamp_ns is not None else int(round(frame.t_s * 1e9))
                result_bag.write(t_ns, est if est is not None and est.status != "lost" else None, command)
            if est is not None and est.status != "lost":
                poses[j] = est.body2cam
            counts["frames"] += 1
            stamps.append(frame.t_s)
            if est is not None:
                counts["estimates"] += 1
                counts[est.status] = counts.get(est.status, 0) + 1
            if overlay is not None or video is not None:
                drawn = draw_overlay(frame.left, left, est, tracker.config.noise.pcutoff, (frame.right, right))
                if overlay is not None:
                    atomic_image(overlay / f"{j:06d}.png", drawn)
                if video is not None:
                    video.write(drawn)
            if progress is not None and j % 50 == 0:
                progress(j)
    if tum_path is not None:
        T = np.full((len(stamps), 4, 4), np.nan)
        for j, pose in poses.items():
            T[j] = pose
        write_tum(tum_path, np.array(stamps), T, comment=f"f2f_track tracker, body2cam, on {log_path}")
    return counts
