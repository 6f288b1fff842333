"""One camera's intrinsics and lens distortion, and the projections through it.

Pixels are raw (distorted) image pixels unless a name says ``rect``; normalised image
coordinates are ``x = X/Z, y = Y/Z`` in the camera's own optical frame (x right, y down, z
forward). See docs/conventions.md.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from f2f_track.errors import CalibrationError

__all__ = ["Camera", "DISTORTION_MODELS", "N_RADTAN"]

#: ``radtan``: OpenCV's polynomial model (ROS ``plumb_bob`` is its first 5 coefficients,
#: ``rational_polynomial`` its first 8; 12 and 14 add thin-prism and tilt terms).
#: ``equidistant``: OpenCV's fisheye model, coefficients k1..k4 (Kalibr and ROS ``equidistant``).
DISTORTION_MODELS = ("radtan", "equidistant")
N_RADTAN = 14  # radtan coefficients are stored padded to OpenCV's full length
_RADTAN_LENGTHS = (4, 5, 8, 12, 14)
_ZERO3 = np.zeros(3)
# 30 fixed-point iterations leave < 1e-9 px on the shipped rigs (k1 down to -0.28), a third of
# the time of iterating to machine precision; OpenCV's default (5) leaves ~0.1 px there
_UNDISTORT_CRITERIA = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 30, 1e-14)


def _readonly(a) -> np.ndarray:
    a = np.array(a, dtype=np.float64)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class Camera:
    """A pinhole camera with lens distortion.

    Parameters
    ----------
    K : array_like, shape (3, 3)
        Intrinsic matrix ``[[fx, s, cx], [0, fy, cy], [0, 0, 1]]``, pixels.
    D : array_like, shape (n,)
        Distortion coefficients in OpenCV's order; ``radtan`` takes 4, 5, 8, 12 or 14 (stored
        padded with zeros to 14), ``equidistant`` exactly 4.
    size : tuple of int
        ``(width_px, height_px)``.
    model : str
        One of :data:`DISTORTION_MODELS`.

    Raises
    ------
    CalibrationError
        Wrong shapes, non-finite values, non-positive focal length, a K whose last row is not
        ``(0, 0, 1)``, an unknown distortion model, or a non-positive image size. The ``field``
        is one of ``K``, ``D``, ``model``, ``size``.
    """

    K: np.ndarray
    D: np.ndarray
    size: tuple[int, int]
    model: str = "radtan"

    def __post_init__(self):
        if self.model not in DISTORTION_MODELS:
            raise CalibrationError(
                f"unknown distortion model {self.model!r}; expected one of {DISTORTION_MODELS}", field="model"
            )
        K = _matrix(self.K, (3, 3), "K")
        if K[0, 0] <= 0 or K[1, 1] <= 0:
            raise CalibrationError(f"focal lengths must be positive, got fx={K[0, 0]}, fy={K[1, 1]}", field="K")
        if not (MIN_FOCAL_PX <= K[0, 0] <= MAX_FOCAL_PX and MIN_FOCAL_PX <= K[1, 1] <= MAX_FOCAL_PX):
            raise CalibrationError(f"focal lengths fx={K[0, 0]:g}, fy={K[1, 1]:g} px are not a camera's (expected "
                                   f"{MIN_FOCAL_PX:g} to {MAX_FOCAL_PX:g} px)", field="K")  # fmt: skip
        if not np.allclose(K[2], (0.0, 0.0, 1.0)) or K[1, 0] != 0.0:
            raise CalibrationError(f"K must be upper triangular with last row (0, 0, 1), got {K.tolist()}", field="K")
        object.__setattr__(self, "K", _readonly(K))
        object.__setattr__(self, "D", _readonly(_distortion(self.D, self.model)))
        size = _size(self.size)
        if not (-size[0] <= K[0, 2] <= 2 * size[0] and -size[1] <= K[1, 2] <= 2 * size[1]):
            raise CalibrationError(f"principal point ({K[0, 2]:g}, {K[1, 2]:g}) px is far outside the {size[0]}x"
                                   f"{size[1]} image", field="K")  # fmt: skip
        object.__setattr__(self, "size", size)

    def __eq__(self, other):
        return (isinstance(other, Camera) and self.model == other.model and self.size == other.size
                and np.array_equal(self.K, other.K) and np.array_equal(self.D, other.D))  # fmt: skip

    __hash__ = None

    @property
    def D_short(self) -> np.ndarray:
        """The distortion coefficients trimmed to the shortest standard length that holds them."""
        if self.model == "equidistant":
            return self.D.copy()
        last = int(np.max(np.flatnonzero(self.D), initial=-1)) + 1
        return self.D[: next(n for n in _RADTAN_LENGTHS if n >= last)].copy()

    def scaled(self, factor: float, size: tuple[int, int]) -> Camera:
        """The camera for images resized by ``factor`` (pixel centres map as (u + 0.5) f - 0.5)."""
        K = self.K.copy()
        K[:2, :] *= factor
        K[0, 2] += 0.5 * factor - 0.5
        K[1, 2] += 0.5 * factor - 0.5
        return Camera(K, self.D, size, self.model)

    def project(self, P_cam) -> np.ndarray:
        """Project points in this camera's frame, shape (N, 3), metres, to raw pixels (N, 2).

        Points must lie in front of the camera (Z > 0); this is not checked here.
        """
        P = np.ascontiguousarray(P_cam, dtype=np.float64).reshape(-1, 1, 3)
        if self.model == "equidistant":
            uv, _ = cv2.fisheye.projectPoints(P, _ZERO3, _ZERO3, self.K, self.D)
        else:
            uv, _ = cv2.projectPoints(P, _ZERO3, _ZERO3, self.K, self.D)
        return uv.reshape(-1, 2)

    def undistort(self, uv_px, R=None, P=None) -> np.ndarray:
        """Raw pixels (N, 2) to normalised coordinates (or, given ``R``, ``P``, rectified pixels).

        Iterates to < 1e-9 px (OpenCV's default stops after 5 iterations, which leaves
        errors of 1e-4 under strong distortion).
        """
        uv = np.ascontiguousarray(uv_px, dtype=np.float64).reshape(-1, 1, 2)
        if self.model == "equidistant":
            out = cv2.fisheye.undistortPoints(uv, self.K, self.D, R=R, P=P, criteria=_UNDISTORT_CRITERIA)
        else:
            out = cv2.undistortPoints(uv, self.K, self.D, R=R, P=P, criteria=_UNDISTORT_CRITERIA)
        return out.reshape(-1, 2)

    def in_image(self, uv_px) -> np.ndarray:
        """Boolean mask of pixels inside the image, [-0.5, size - 0.5) on each axis."""
        uv = np.asarray(uv_px, dtype=np.float64).reshape(-1, 2)
        w, h = self.size
        return (uv[:, 0] >= -0.5) & (uv[:, 0] < w - 0.5) & (uv[:, 1] >= -0.5) & (uv[:, 1] < h - 0.5)


#: Plausible calibrations: a focal length of 1 to 100,000 px, images up to 65,536 px a side.
MIN_FOCAL_PX, MAX_FOCAL_PX, MAX_IMAGE_PX = 1.0, 1e5, 65536


def _no_bools(value):
    """``value`` (nested lists) with booleans refused: YAML's ``true`` is not the number 1."""
    if isinstance(value, bool | np.bool_):
        raise TypeError("a boolean is not a number")
    if isinstance(value, list | tuple):
        return [_no_bools(v) for v in value]
    return value


def numbers(value) -> np.ndarray:
    """``value`` as float64, or TypeError/ValueError for non-numbers, booleans and numbers too
    large for a float (a 400-digit integer)."""
    try:
        return np.array(_no_bools(value), dtype=np.float64)
    except OverflowError as exc:
        raise ValueError(f"a number too large ({exc})") from None


def _matrix(value, shape, name) -> np.ndarray:
    try:
        a = numbers(value)
    except (TypeError, ValueError):
        raise CalibrationError(f"expected numbers of shape {shape}, got {value!r}", field=name) from None
    if a.size == np.prod(shape) and a.shape != shape:
        a = a.reshape(shape)
    if a.shape != shape:
        raise CalibrationError(f"expected shape {shape}, got {a.shape}", field=name)
    if not np.isfinite(a).all():
        raise CalibrationError(f"contains non-finite values: {a.tolist()}", field=name)
    return a


def _distortion(value, model) -> np.ndarray:
    try:
        d = numbers(value).ravel()
    except (TypeError, ValueError):
        raise CalibrationError(f"expected a list of numbers, got {value!r}", field="D") from None
    if not np.isfinite(d).all():
        raise CalibrationError(f"contains non-finite values: {d.tolist()}", field="D")
    if model == "equidistant":
        if d.size != 4:
            raise CalibrationError(f"equidistant (fisheye) takes 4 coefficients, got {d.size}", field="D")
        return d
    if d.size not in _RADTAN_LENGTHS and d.size != 0:
        raise CalibrationError(f"radtan takes 4, 5, 8, 12 or 14 coefficients, got {d.size}", field="D")
    return np.concatenate([d, np.zeros(N_RADTAN - d.size)])


def _size(value) -> tuple[int, int]:
    try:
        w, h = numbers(value).tolist()
    except (TypeError, ValueError):
        raise CalibrationError(f"expected (width_px, height_px), got {value!r:.80}", field="size") from None
    if not (0 < w <= MAX_IMAGE_PX and 0 < h <= MAX_IMAGE_PX and w == int(w) and h == int(h)):
        raise CalibrationError(f"image size must be whole pixels from 1 to {MAX_IMAGE_PX}, got {value!r:.80}",
                               field="size")  # fmt: skip
    return int(w), int(h)
