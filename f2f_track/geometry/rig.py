"""The stereo rig: two cameras and the transform between them.

``camL2camR`` is OpenCV's stereo ``R, T``: ``X_R = R X_L + T``. The left camera's optical frame
is the reference frame of everything downstream (docs/conventions.md).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import cv2
import numpy as np

from f2f_track.errors import CalibrationError
from f2f_track.geometry.camera import Camera

__all__ = ["StereoRig", "Rectification"]

_ORTHO_TOL = 1e-6


#: Plausible stereo rigs: 1 mm to 100 m between the cameras, at most 45 degrees between them.
MIN_BASELINE_M, MAX_BASELINE_M, MAX_RELATIVE_ROTATION_DEG = 1e-3, 100.0, 45.0


def _check_rectification(rect, baseline_m: float) -> None:
    """A rectification every later step can use: finite, a positive focal length and the
    baseline it was given (OpenCV returns garbage, not an error, for rigs it cannot rectify)."""
    P1, P2 = np.asarray(rect.P1), np.asarray(rect.P2)
    if not (np.isfinite(P1).all() and np.isfinite(P2).all() and np.isfinite(rect.R1).all()):
        raise CalibrationError("the rig does not rectify (OpenCV's stereoRectify gives non-finite values)", field="R")
    f = P1[0, 0]
    if not (f > 0 and abs(-P2[0, 3] / f - baseline_m) < 1e-6 * max(1.0, baseline_m)):
        raise CalibrationError(f"the rig does not rectify (focal {f:g} px, baseline {-P2[0, 3] / f if f else 0:g} m "
                               f"for {baseline_m:g} m)", field="R")  # fmt: skip


@dataclass(frozen=True)
class Rectification:
    """Rectifying rotations and projections of a rig (OpenCV ``stereoRectify``, zero disparity).

    ``X_rectL = R1 X_L`` and ``X_rectR = R2 X_R``; both rectified cameras share the focal length
    ``f_px`` and principal point ``(cx_px, cy_px)``; the right one sits at ``+baseline_m`` on the
    rectified x axis.
    """

    R1: np.ndarray
    R2: np.ndarray
    P1: np.ndarray
    P2: np.ndarray

    @property
    def f_px(self) -> float:
        return float(self.P1[0, 0])

    @property
    def baseline_m(self) -> float:
        return float(-self.P2[0, 3] / self.P2[0, 0])


@dataclass(frozen=True, eq=False)
class StereoRig:
    """A calibrated horizontal stereo pair, left camera first.

    Parameters
    ----------
    left, right : Camera
        Both cameras, with the same image size.
    R : array_like, shape (3, 3)
        Rotation of ``camL2camR``.
    T : array_like, shape (3,)
        Translation of ``camL2camR``, metres; about ``(-baseline_m, 0, 0)``.

    Raises
    ------
    CalibrationError
        ``R`` not a rotation (orthonormality to 1e-6, det +1), ``T`` non-finite or zero, a
        baseline more vertical than horizontal, a right camera left of the left one
        (``T[0] > 0``), or image sizes that differ. Fields: ``R``, ``T``, ``size``.
    """

    left: Camera
    right: Camera
    R: np.ndarray
    T: np.ndarray

    def __post_init__(self):
        R = np.array(self.R, dtype=np.float64)
        T = np.array(self.T, dtype=np.float64).reshape(-1)
        if R.shape != (3, 3) or not np.isfinite(R).all():
            raise CalibrationError(f"expected a finite 3x3 rotation, got {R.tolist()}", field="R")
        err = np.abs(R.T @ R - np.eye(3)).max()
        if err > _ORTHO_TOL or np.linalg.det(R) < 0:
            raise CalibrationError(f"not a rotation: |R^T R - I| = {err:.2e}, det = {np.linalg.det(R):.6f}", field="R")
        if T.shape != (3,) or not np.isfinite(T).all():
            raise CalibrationError(f"expected 3 finite numbers, got {T.tolist()}", field="T")
        if np.linalg.norm(T) < 1e-6:
            raise CalibrationError(f"zero baseline: |T| = {np.linalg.norm(T):.3g} m", field="T")
        baseline = np.linalg.norm(T)
        if not MIN_BASELINE_M <= baseline <= MAX_BASELINE_M:
            raise CalibrationError(f"baseline |T| = {baseline:.3g} m is not a stereo rig's (expected "  # fmt: skip
                                   f"{MIN_BASELINE_M:g} to {MAX_BASELINE_M:g} m; T is in metres)", field="T")
        angle = np.degrees(np.arccos(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0)))
        if angle > MAX_RELATIVE_ROTATION_DEG:
            raise CalibrationError(f"the cameras are turned {angle:.1f} deg from each other; a stereo pair that "
                                   f"rectifies turns at most {MAX_RELATIVE_ROTATION_DEG:g} deg", field="R")  # fmt: skip
        if abs(T[1]) >= abs(T[0]):
            raise CalibrationError(
                f"vertical baseline T = {T.tolist()}: only horizontal pairs are supported", field="T"
            )
        if T[0] > 0:
            raise CalibrationError(
                f"T[0] = {T[0]} > 0: the 'right' camera is left of the 'left' one; swap them", field="T"
            )
        if self.left.size != self.right.size:
            raise CalibrationError(f"left image size {self.left.size} != right {self.right.size}", field="size")
        R.setflags(write=False)
        T.setflags(write=False)
        object.__setattr__(self, "R", R)
        object.__setattr__(self, "T", T)
        _check_rectification(self.rectification, np.linalg.norm(T))

    def __eq__(self, other):
        return (isinstance(other, StereoRig) and self.left == other.left and self.right == other.right
                and np.array_equal(self.R, other.R) and np.array_equal(self.T, other.T))  # fmt: skip

    __hash__ = None

    @property
    def size(self) -> tuple[int, int]:
        """``(width_px, height_px)`` of both images."""
        return self.left.size

    @property
    def baseline_m(self) -> float:
        return float(np.linalg.norm(self.T))

    @property
    def K_left(self) -> np.ndarray:
        return self.left.K

    @property
    def K_right(self) -> np.ndarray:
        return self.right.K

    @property
    def camL2camR(self) -> np.ndarray:
        """4x4 homogeneous transform taking left-camera coordinates into the right camera."""
        M = np.eye(4)
        M[:3, :3], M[:3, 3] = self.R, self.T
        return M

    @cached_property
    def rectification(self) -> Rectification:
        """Computed once per rig; distortion does not change the rotations, so it is left out."""
        zero = np.zeros(5)
        R1, R2, P1, P2, *_ = cv2.stereoRectify(
            self.left.K, zero, self.right.K, zero, self.size, self.R, self.T.reshape(3, 1),
            flags=cv2.CALIB_ZERO_DISPARITY, alpha=0,
        )  # fmt: skip
        return Rectification(R1, R2, P1, P2)

    def scaled(self, factor: float) -> StereoRig:
        """The rig for images resized by ``factor`` (e.g. 0.4: 1600x1200 -> 640x480).

        Raises
        ------
        ValueError
            ``factor`` not positive, or the resized image size not a whole number of pixels.
        """
        w, h = (factor * s for s in self.size)
        if not (factor > 0 and abs(w - round(w)) < 1e-9 and abs(h - round(h)) < 1e-9):
            raise ValueError(f"factor {factor} must be > 0 and give whole pixels from {self.size}, got ({w}, {h})")
        size = (round(w), round(h))
        return StereoRig(self.left.scaled(factor, size), self.right.scaled(factor, size), self.R, self.T)
