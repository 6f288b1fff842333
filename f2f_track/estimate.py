"""What every method returns per frame: the :class:`Estimate`.

Frames, units and orders: docs/conventions.md. All arrays are read-only.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

__all__ = ["Estimate", "STATUSES", "COVARIANCE_ORDER"]

#: Values of :attr:`Estimate.status`.
STATUSES = ("initializing", "tracking", "coasting", "lost")
#: Tangent order of :attr:`Estimate.covariance`: GTSAM's Pose3, rotation first (radians), then
#: translation (metres), both about the body frame (right perturbation ``body2cam * Exp(xi)``).
COVARIANCE_ORDER = ("rot_x", "rot_y", "rot_z", "t_x", "t_y", "t_z")


@dataclass(frozen=True, eq=False)
class Estimate:
    """One frame's estimate of the diver and the image setpoint.

    Attributes
    ----------
    t_s : float
        Timestamp of the frame, seconds.
    status : str
        One of :data:`STATUSES`.
    body2cam : ndarray, shape (4, 4)
        Body frame into the left camera's optical frame (metres).
    shape_body : ndarray, shape (6, 3)
        The six keypoints in the body frame, metres (the body shape the setpoint keeps).
    setpoint_px : ndarray, shape (6, 2)
        Desired keypoint positions s* in raw (distorted) left-image pixels.
    setpoint_norm : ndarray, shape (6, 2)
        The same in normalised left-camera coordinates (x = X/Z, y = Y/Z).
    setpoint_depth_m : ndarray, shape (6,)
        Depths Z* of the keypoints at the setpoint, metres.
    features_px : ndarray, shape (6, 2)
        Current keypoint positions s in raw left-image pixels (predicted where not observed).
    depth_m : ndarray, shape (6,)
        Current keypoint depths Z along the left optical axis, metres.
    covariance : ndarray, shape (6, 6), or None
        Covariance of ``body2cam`` in :data:`COVARIANCE_ORDER`; None where the method has none.
    flags : tuple of str
        What the method noticed in this frame, e.g. ``"swap:left:shoulders"`` (a left/right label
        swap in the left view, corrected) or ``"outlier:right:neck"`` (a detection rejected).
    orientation_ambiguous : bool
        The data do not yet tell the estimated turn from its mirror (:mod:`f2f_track.tracker.mirror`):
        a controller should not turn toward the face-to-face pose yet (``Tracker.ibvs`` holds
        the turn and only approaches and centres).
    """

    t_s: float
    status: str
    body2cam: np.ndarray
    shape_body: np.ndarray
    setpoint_px: np.ndarray
    setpoint_norm: np.ndarray
    setpoint_depth_m: np.ndarray
    features_px: np.ndarray
    depth_m: np.ndarray
    covariance: np.ndarray | None = None
    flags: tuple[str, ...] = ()
    orientation_ambiguous: bool = False

    def __post_init__(self):
        if self.status not in STATUSES:
            raise ValueError(f"status must be one of {STATUSES}, got {self.status!r}")
        for name in _ARRAY_FIELDS:
            value = getattr(self, name)
            if value is not None:
                value = np.array(value, dtype=np.float64)
                value.setflags(write=False)
                object.__setattr__(self, name, value)
        object.__setattr__(self, "t_s", float(self.t_s))


_ARRAY_FIELDS = tuple(f.name for f in fields(Estimate) if f.name not in ("t_s", "status", "flags",
                                                                          "orientation_ambiguous"))
