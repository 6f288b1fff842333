"""From stereo images to a log: detect keypoints in both views, track, write the log and overlays.

Sources of stereo frames (:class:`StereoFrame`): two image folders (paired in sorted file-name
order), two videos (paired frame by frame), or a ROS 1 / ROS 2 bag (:mod:`f2f_track.io.bag`).
Every frame's images must have the rig's image size. :func:`track_images` runs the detector and
the tracker and writes the log format of :mod:`f2f_track.io.log` (so ``f2f-track replay``
evaluates it), and, on request, overlay PNGs with the keypoints, the setpoint and the status.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from f2f_track.errors import ImageError
from f2f_track.estimate import Estimate
from f2f_track.io.log import LogWriter
from f2f_track.io.outputs import atomic_image, atomic_path
from f2f_track.io.tum import write_tum
from f2f_track.rig import StereoRig
from f2f_track.tracker import Tracker

__all__ = ["IMAGE_SUFFIXES", "StereoFrame", "folder_pairs", "video_pairs", "track_images", "draw_overlay"]

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".pgm", ".ppm")


@dataclass(frozen=True)
class StereoFrame:
    """One stereo frame: time (s), both images (H, W, 3) uint8 BGR, where they came from, and the
    exact stamp in nanoseconds where there is one (a bag's: a float of seconds since 1970 keeps
    only a quarter of a microsecond)."""

    t_s: float
    left: np.ndarray
    right: np.ndarray
    source: tuple[str, str]
    stamp_ns: int | None = None


#: How JPEG and PNG files begin and end; OpenCV decodes a truncated file silently (the rest grey).
_MARKERS = ((b"\xff\xd8\xff", b"\xff\xd9"), (b"\x89PNG\r\n\x1a\n", b"IEND\xaeB`\x82"))


def _truncated(path: Path) -> bool:
    """A JPEG or PNG (by its first bytes) without its end-of-image marker."""
    try:
        with open(path, "rb") as f:
            head = f.read(8)
            f.seek(max(0, path.stat().st_size - 64))
            tail = f.read()
    except OSError as exc:
        raise ImageError(f"{path}: cannot read ({exc})") from None
    return any(head.startswith(start) and end not in tail for start, end in _MARKERS)


def _read(path: Path) -> np.ndarray:
    if _truncated(path):
        raise ImageError(f"{path}: truncated (no end-of-image marker); not decoding a partial picture")
    img = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if img is None:
        raise ImageError(f"{path}: cannot read as an image")
    return img


def _images(folder: Path) -> list[Path]:
    if not folder.is_dir():
        raise ImageError(f"{folder}: not a folder of images")
    files = sorted(p for p in folder.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES)
    if not files:
        raise ImageError(f"{folder}: no images ({', '.join(IMAGE_SUFFIXES)})")
    return files


def folder_pairs(left_dir, right_dir, rate_hz: float = 15.0, timestamps=None) -> Iterator[StereoFrame]:
    """Pairs of images from two folders in sorted file-name order; times from ``rate_hz`` or one
    per pair from ``timestamps`` (an array). Raises ImageError for unequal counts."""
    left, right = _images(Path(left_dir)), _images(Path(right_dir))
    if len(left) != len(right):
        raise ImageError(f"{left_dir} has {len(left)} images, {right_dir} {len(right)}: they must pair one to one")
    t = np.arange(len(left)) / rate_hz if timestamps is None else np.asarray(timestamps, dtype=np.float64)
    if t.size != len(left):
        raise ImageError(f"{t.size} timestamps for {len(left)} image pairs")
    for j, (lp, rp) in enumerate(zip(left, right, strict=True)):
        yield StereoFrame(float(t[j]), _read(lp), _read(rp), (str(lp), str(rp)))


def video_pairs(left_video, right_video, rate_hz: float | None = None) -> Iterator[StereoFrame]:
    """Frames of two videos, paired frame by frame; times from the left video's frame rate (or
    ``rate_hz``). Stops at the shorter video."""
    caps = [cv2.VideoCapture(str(v)) for v in (left_video, right_video)]
    for cap, v in zip(caps, (left_video, right_video), strict=True):
        if not cap.isOpened():
            raise ImageError(f"{v}: cannot open as a video")
    fps = rate_hz or caps[0].get(cv2.CAP_PROP_FPS) or 15.0
    j = 0
    try:
        while True:
            ok_l, left = caps[0].read()
            ok_r, right = caps[1].read()
            if not (ok_l and ok_r):
                return
            yield StereoFrame(j / fps, left, right, (f"{left_video}#{j}", f"{right_video}#{j}"))
            j += 1
    finally:
        for cap in caps:
            cap.release()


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
    ``result_bag`` (a :class:`~f2f_track.io.bag.ResultBag`): also as ROS 2 messages.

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
            command = tracker.command(est)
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
