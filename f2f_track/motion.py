"""The camera's own motion between frames (ego-motion), checked and accumulated.

``Tracker.update(t_s, left, right, camera_motion=...)`` takes the left camera's motion since the
previous call: ``cam2prevcam`` (4, 4), the current left optical frame's pose in the previous
one (it maps current camera coordinates into the previous camera's), and its covariance (6, 6)
in GTSAM's Pose3 tangent order, rotation first (rad), then translation (m), as a right
perturbation ``cam2prevcam * Exp(xi)`` (docs/conventions.md). It may come from odometry, a DVL
and IMU, visual odometry or the integrated commanded twist.

A motion that is not a rigid transform, not finite, or absurd for one frame is refused with a
reason (counted by the tracker); the tracker then treats that interval as one of unknown motion.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from f2f_track.geometry.se3 import exp_twist, log_twist, pose_adjoint, to_gtsam_order

__all__ = ["CameraMotion", "MotionLimits", "check_camera_motion", "MotionAccumulator", "relative_error_motion",
           "commanded_camera_motion"]

_RIGID_TOL = 1e-6
_EYE3 = np.eye(3)
_LAST_ROW = np.array([0.0, 0.0, 0.0, 1.0])


def _positive_definite(cov: np.ndarray) -> bool:
    try:
        np.linalg.cholesky(cov)
    except np.linalg.LinAlgError:
        return False
    return True


class CameraMotion(NamedTuple):
    """``cam2prevcam`` (4, 4) and ``covariance`` (6, 6), rotation first (see the module)."""

    cam2prevcam: np.ndarray
    covariance: np.ndarray


def relative_error_motion(cam2prevcam, rel_sigma: float, floor_sigma: float = 1e-3) -> CameraMotion:
    """A measured or assumed motion with a covariance of ``rel_sigma`` of its own size per axis
    (plus ``floor_sigma``, rad or m): the standard deviation of each twist component is
    ``rel_sigma * |component| + floor_sigma``, diagonal, in the tracker's order (rotation first)."""
    if not (math.isfinite(rel_sigma) and rel_sigma >= 0 and math.isfinite(floor_sigma) and floor_sigma > 0):
        raise ValueError(f"need rel_sigma >= 0 and floor_sigma > 0, got {rel_sigma!r}, {floor_sigma!r}")
    T = np.asarray(cam2prevcam, dtype=np.float64)
    sigma = np.abs(log_twist(T)) * rel_sigma + floor_sigma  # linear first
    return CameraMotion(T, to_gtsam_order(np.diag(sigma**2)))


def commanded_camera_motion(twist_cam, dt_s: float, rel_sigma: float = 0.3) -> CameraMotion:
    """The camera's motion over ``dt_s`` had it moved exactly as commanded: the twist ``(vx, vy,
    vz, wx, wy, wz)`` in the left optical frame (as :meth:`Tracker.ibvs` gives it) integrated for
    the interval, with ``rel_sigma`` of its size as the error (the vehicle's own dynamics, its
    speed limits, a current). For a robot without odometry: feed the command it acted on over the
    interval as the next frame's ``camera_motion`` (docs/conventions.md)."""
    if not (math.isfinite(dt_s) and dt_s >= 0):
        raise ValueError(f"dt_s must be a finite interval >= 0, got {dt_s!r}")
    twist = np.asarray(twist_cam, dtype=np.float64)
    if twist.shape != (6,) or not np.isfinite(twist).all():
        raise ValueError(f"twist_cam must be 6 finite numbers (vx, vy, vz, wx, wy, wz), got {twist_cam!r}")
    return relative_error_motion(exp_twist(twist, dt_s), rel_sigma)


@dataclass(frozen=True)
class MotionLimits:
    """What one interval's camera motion may be: at most ``max_speed_m_per_s`` and
    ``max_rate_rad_per_s`` times the interval (plus ``slack_s`` of either, for clock jitter);
    ``default_sigma_rad``/``default_sigma_m``: the covariance of a motion given without one."""

    max_speed_m_per_s: float = 3.0
    max_rate_rad_per_s: float = 3.0
    slack_s: float = 0.1
    default_sigma_rad: float = 0.01
    default_sigma_m: float = 0.01


def check_camera_motion(value, dt_s: float | None, limits: MotionLimits) -> tuple[CameraMotion | None, str]:
    """``(motion, "")`` for a usable camera motion, ``(None, reason)`` otherwise.

    ``value`` is a :class:`CameraMotion`, a ``(cam2prevcam, covariance)`` pair, or a bare 4x4
    (then the covariance is ``limits``' default). ``dt_s`` is the time since the previous frame
    (None: not known, only the rigidity and finiteness are checked). Never raises.
    """
    try:
        if isinstance(value, tuple | list) and len(value) == 2:
            T, cov = np.array(value[0], dtype=np.float64), np.array(value[1], dtype=np.float64)
        else:
            T = np.array(value, dtype=np.float64)
            cov = np.diag([limits.default_sigma_rad**2] * 3 + [limits.default_sigma_m**2] * 3)
    except (TypeError, ValueError, OverflowError) as exc:
        return None, f"not a 4x4 transform and a 6x6 covariance ({exc})"
    if T.shape != (4, 4) or cov.shape != (6, 6):
        return None, f"shapes {T.shape} and {cov.shape}, expected (4, 4) and (6, 6)"
    if not (np.isfinite(T).all() and np.isfinite(cov).all()):
        return None, "not finite"
    R = T[:3, :3]
    (a, b, c), (d, e, f), (g, h, k) = R.tolist()
    det = a * (e * k - f * h) - b * (d * k - f * g) + c * (d * h - e * g)
    orthonormal = float(np.abs(R.T @ R - _EYE3).max()) <= _RIGID_TOL
    if det <= 0 or not orthonormal or float(np.abs(T[3] - _LAST_ROW).max()) > _RIGID_TOL:
        return None, "not a rigid transform (rotation not orthonormal, or last row not 0 0 0 1)"
    if float(np.abs(cov - cov.T).max()) > 1e-12 + 1e-9 * float(np.abs(cov).max()) or not _positive_definite(cov):
        return None, "covariance not symmetric positive definite"
    if dt_s is not None:
        span = max(dt_s, 0.0) + limits.slack_s
        x, y, z = T[:3, 3].tolist()
        dist = math.sqrt(x * x + y * y + z * z)
        angle = math.acos(min(max((a + e + k - 1.0) / 2.0, -1.0), 1.0))
        if dist > limits.max_speed_m_per_s * span or angle > limits.max_rate_rad_per_s * span:
            return None, (f"absurd for {dt_s:.3f} s: {dist:.3f} m and {math.degrees(angle):.1f} deg "
                          f"(limits {limits.max_speed_m_per_s} m/s, {limits.max_rate_rad_per_s} rad/s)")  # fmt: skip
    return CameraMotion(T, cov), ""


class MotionAccumulator:
    """The camera's motion since the last frame the tracker used, composed over the calls in
    between (frames it rejected or skipped still moved the camera). Unknown as soon as one call
    in the interval had none."""

    def __init__(self):
        self.reset(known=False)

    def reset(self, known: bool = True) -> None:
        """Start a new interval at the frame just used."""
        self.T = np.eye(4)
        self.cov = np.zeros((6, 6))
        self.known = known
        self.calls = 0

    def add(self, motion: CameraMotion | None) -> None:
        self.calls += 1
        if motion is None:
            self.known = False
            return
        if self.calls == 1:  # the interval's first: nothing to compose with
            self.T, self.cov = motion.cam2prevcam, motion.covariance
            return
        # (A Exp(a)) (B Exp(b)) = A B Exp(Ad(B^-1) a) Exp(b): first-order covariance propagation
        Ad = pose_adjoint(np.linalg.inv(motion.cam2prevcam))
        self.cov = Ad @ self.cov @ Ad.T + motion.covariance
        self.T = self.T @ motion.cam2prevcam

    def take(self) -> CameraMotion | None:
        """The interval's motion (None if unknown), and a new interval."""
        out = CameraMotion(self.T, self.cov) if self.known and self.calls else None
        self.reset()
        return out
