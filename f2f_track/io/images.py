"""Sources of stereo frames: two image folders (paired in sorted file-name order) or two videos
(paired frame by frame); a bag's frames come from :mod:`f2f_track.ros.bag`.

Every source yields :class:`StereoFrame`: the time, both images (BGR uint8) and where they came
from. A JPEG or PNG cut short is refused, never decoded as a partly grey picture.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from f2f_track.errors import ImageError

__all__ = ["IMAGE_SUFFIXES", "StereoFrame", "folder_pairs", "read_image", "video_pairs"]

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


def read_image(path: Path) -> np.ndarray:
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
        yield StereoFrame(float(t[j]), read_image(lp), read_image(rp), (str(lp), str(rp)))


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
