"""The camera motion given with each call, checked (:func:`f2f_track.motion.check_camera_motion`)
and composed over the calls since the last frame the tracker used."""

from __future__ import annotations

import logging

import numpy as np

from f2f_track.motion import CameraMotion, MotionAccumulator, MotionLimits, check_camera_motion

__all__ = ["CameraMotionInput"]

log = logging.getLogger("f2f_track.tracker")


class CameraMotionInput:
    """The tracker's intake of ``camera_motion``: each call's checked against ``limits`` and the
    time since the previous call, and composed until a frame is used (:meth:`take`)."""

    def __init__(self, limits: MotionLimits):
        self.limits = limits
        self.interval = MotionAccumulator()
        self._last_call_t: float | None = None

    def add(self, t_s, camera_motion) -> bool | None:
        """Take one call's motion: True where used, False where refused (logged: the interval
        is then one of unknown motion), None where none was given."""
        try:
            t = float(t_s)
        except (TypeError, ValueError, OverflowError):
            t = float("nan")
        dt = t - self._last_call_t if self._last_call_t is not None and np.isfinite(t) else None
        if np.isfinite(t):
            self._last_call_t = t
        if camera_motion is None:
            self.interval.add(None)
            return None
        motion, reason = check_camera_motion(camera_motion, dt, self.limits)
        if motion is None:
            log.warning("t=%s s: camera_motion refused (%s); interval of unknown motion", t_s, reason)
        self.interval.add(motion)
        return motion is not None

    def take(self) -> CameraMotion | None:
        """The motion since the last frame used (None: unknown), and a new interval."""
        return self.interval.take()

    def forget(self) -> None:
        """The interval's motion is lost (a frame used without it)."""
        self.interval.known = False
