"""What the real-image detectors share: square regions of interest turned upright, the crop
they cut, and the base of a detector that follows each view's region from frame to frame
(:class:`RegionDetector`), the two views of a stereo frame run side by side.
"""

from __future__ import annotations

import copy
import math
import os
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor, wait
from dataclasses import dataclass

import cv2
import numpy as np

from f2f_track.detect.imaging import auto_white_balance
from f2f_track.errors import DetectorError

__all__ = ["Roi", "roi_from_points", "warp_crop", "RegionDetector", "pair_means"]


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


def pair_means(points: np.ndarray, scores: np.ndarray, pairs) -> np.ndarray:
    """Our six keypoints (6, 3) ``(u_px, v_px, likelihood)``: each the mean of a pair of a
    network's points ``(M, >=2)`` (the same index twice: that point itself), its likelihood the
    lower of the pair's ``scores``."""
    a, b = np.asarray(pairs).T
    return np.column_stack([0.5 * (points[a, :2] + points[b, :2]), np.minimum(scores[a], scores[b])])


class RegionDetector:
    """A detector that looks at one region of interest of an image at a time.

    A subclass sets ``card`` (with ``white_balance_above_cast``), ``stats`` and ``_rois`` (a
    dict) and gives ``_one(image, roi) -> (keypoints (6, 3), next region or None)``: ``roi``
    None means the whole image is searched. ``detect(images)`` treats each image on its own;
    ``stereo(left, right)`` keeps each view's region from frame to frame; ``detect(images,
    rois=...)`` takes the regions from the caller (a person's box, a tracker's prediction:
    :meth:`roi_from_box`).

    **Both views at once.** Given :meth:`side_by_side` (``from_card`` does it when its sessions
    have two threads or more), ``stereo`` runs the two views at the same time, each on a session
    of half the threads (one session shared by both views: onnxruntime's ``run`` may be called
    from two threads). On two cores that is one thread a view instead of two threads a view
    taking turns: small layers split over two threads wait on each other. The keypoints are the
    same; ``tests/detect/test_movenet.py`` compares them.
    """

    card = None
    stats: dict
    _rois: dict
    _views: list | None = None  # the two views' detectors (side by side), or None: one view after the other
    _pool: ThreadPoolExecutor | None = None
    _pool_pid: int | None = None

    def side_by_side(self, half: RegionDetector) -> None:
        """Run the two views of :meth:`stereo` at the same time on ``half``, the same model on
        sessions of half the threads."""
        self._views = [half, copy.copy(half)]
        for det in self._views:
            det.stats = dict.fromkeys(self.stats, 0)
        self._pool, self._pool_pid = None, None

    def _right_view_pool(self) -> ThreadPoolExecutor:
        # A pool's thread does not survive a fork: a child process makes its own.
        if self._pool is None or self._pool_pid != os.getpid():
            self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="f2f-right-view")
            self._pool_pid = os.getpid()
        return self._pool

    def _one(self, image: np.ndarray, roi: Roi | None) -> tuple[np.ndarray, Roi | None]:
        raise NotImplementedError

    @staticmethod
    def roi_from_box(x0: float, y0: float, x1: float, y1: float, enlarge: float = 1.0) -> Roi:
        """An upright square region of interest around a person's box (pixels)."""
        return Roi((x0 + x1) / 2, (y0 + y1) / 2, max(x1 - x0, y1 - y0) * enlarge, 0.0)

    @staticmethod
    def _check_image(image, index: int) -> np.ndarray:
        a = np.asarray(image)
        if a.ndim != 3 or a.shape[2] != 3 or a.dtype != np.uint8 or min(a.shape[:2]) < 1:
            raise DetectorError(f"image {index}: expected an (H, W, 3) uint8 BGR array, got {a.dtype} {a.shape}")
        if min(a.shape[:2]) < 16:
            raise DetectorError(f"image {index}: {a.shape[1]}x{a.shape[0]} px is too small for the region of "
                                "interest (at least 16 px a side)")  # fmt: skip
        return a

    def prepare(self, image: np.ndarray, index: int = 0) -> np.ndarray:
        """The image checked, white-balanced where the card says (its colour cast)."""
        return auto_white_balance(self._check_image(image, index), self.card.white_balance_above_cast)

    def detect(self, images: Sequence[np.ndarray], rois: Sequence[Roi | None] | None = None) -> list[np.ndarray]:
        """Keypoints (6, 3) of each image on its own (or in ``rois``); NaN rows where no person
        is found."""
        images = [self.prepare(im, n) for n, im in enumerate(images)]
        rois = [None] * len(images) if rois is None else list(rois)
        return [self._one(im, r)[0] for im, r in zip(images, rois, strict=True)]

    def __call__(self, image: np.ndarray) -> np.ndarray:
        return self.detect([image])[0]

    def reset(self) -> None:
        """Forget the regions of interest of the stream (the next frame searches afresh)."""
        self._rois.clear()

    def _view(self, view: int, image: np.ndarray) -> tuple[np.ndarray, Roi | None]:
        det = self if self._views is None else self._views[view]
        return det._one(det.prepare(image, view), self._rois.get(view))

    def stereo(self, left: np.ndarray, right: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Both views of a frame of a stream, each from its previous frame's region of interest."""
        if np.shape(left)[:2] != np.shape(right)[:2]:
            raise DetectorError(f"left image {np.shape(left)[:2]} and right {np.shape(right)[:2]} differ in size")
        if self._views is None:
            out = [self._view(0, left), self._view(1, right)]
        else:
            right_view = self._right_view_pool().submit(self._view, 1, right)
            try:
                first = self._view(0, left)
            finally:
                wait([right_view])  # the right view never runs on past this call
            out = [first, right_view.result()]
            for det in self._views:  # the views' counters into the detector's own
                for k, v in det.stats.items():
                    self.stats[k] += v
                det.stats = dict.fromkeys(det.stats, 0)
        for view, (_, roi) in enumerate(out):
            self._rois[view] = roi
        return out[0][0], out[1][0]
