"""What the two-stage real-image detectors share: square regions of interest turned upright,
the crop they cut, and model files checked against their card's sha256 before onnxruntime
opens them.

onnxruntime is imported when a session is opened, not with the package.
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from f2f_track.errors import DetectorError

__all__ = ["Roi", "roi_from_points", "warp_crop", "sha256_file", "checked_session", "is_sha256"]


@dataclass(frozen=True)
class Roi:
    """A square region of interest in image pixels: centre, side, and the turn (radians, in the
    image: positive turns the crop's up clockwise) that brings the body's axis upright."""

    cx: float
    cy: float
    side: float
    rotation: float

    def crop_to_image(self, size: int) -> np.ndarray:
        """Affine (2, 3): crop pixel (a, b) of a ``size`` crop -> image pixel."""
        c, s = math.cos(self.rotation), math.sin(self.rotation)
        A = np.array([[c, -s], [s, c]]) * (self.side / size)
        t = np.array([self.cx, self.cy]) - A @ np.full(2, (size - 1) / 2.0)
        return np.hstack([A, t[:, None]])


def roi_from_points(center, scale_point, enlarge: float = 1.25) -> Roi:
    """MediaPipe's alignment: centred on ``center``, side ``2 |scale_point - center| * enlarge``,
    turned so that ``scale_point`` lies straight above ``center``."""
    (x0, y0), (x1, y1) = center, scale_point
    rotation = math.pi / 2 - math.atan2(-(y1 - y0), x1 - x0)
    rotation = (rotation + math.pi) % (2 * math.pi) - math.pi
    return Roi(float(x0), float(y0), float(2.0 * math.hypot(x1 - x0, y1 - y0) * enlarge), rotation)


def warp_crop(image: np.ndarray, roi: Roi, size: int) -> tuple[np.ndarray, np.ndarray]:
    """The ``size`` x ``size`` crop of ``roi`` (black outside the image) and the affine (2, 3)
    from crop pixels to image pixels."""
    M = roi.crop_to_image(size)
    crop = cv2.warpAffine(image, M, (size, size), flags=cv2.WARP_INVERSE_MAP | cv2.INTER_LINEAR,
                          borderMode=cv2.BORDER_CONSTANT)  # fmt: skip
    return crop, M


def sha256_file(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def is_sha256(digest) -> bool:
    return isinstance(digest, str) and len(digest) == 64 and all(c in "0123456789abcdef" for c in digest)


def checked_session(path: Path, digest: str, source: str, providers: Sequence[str] = ("CPUExecutionProvider",),
                    threads: int = 2):  # fmt: skip
    """An onnxruntime session of ``path`` once its sha256 is the card's ``digest``."""
    import onnxruntime as ort

    if not path.is_file():
        raise DetectorError(f"{source}: the model file {path} is missing")
    got = sha256_file(path)
    if got != digest:
        raise DetectorError(f"{path}: sha256 {got} is not the card's {digest}: not the model the card describes")
    opts = ort.SessionOptions()
    opts.intra_op_num_threads = threads
    try:
        return ort.InferenceSession(str(path), opts, providers=list(providers))
    except Exception as exc:  # onnxruntime's own exception types
        raise DetectorError(f"{path}: onnxruntime cannot load it ({exc})") from None
