"""The estimators behind one interface, ``update(t_s, left, right) -> Estimate | None``, by name:
the tracker, the Kalman baseline and the published per-frame method."""

from __future__ import annotations

import logging

from f2f_track.baselines.kalman import KalmanBaseline
from f2f_track.baselines.per_frame import per_frame_setpoint
from f2f_track.errors import KeypointError
from f2f_track.geometry.rig import StereoRig
from f2f_track.tracker import Tracker

__all__ = ["METHODS", "PerFrameMethod", "make_method", "rejected_count"]

log = logging.getLogger(__name__)

METHODS = ("tracker", "kalman", "per-frame")


class PerFrameMethod:
    """The published per-frame method behind the trackers' interface; a frame whose arrays are
    malformed is counted and logged (the method itself raises)."""

    def __init__(self, rig: StereoRig, standoff_m: float):
        self.rig, self.standoff_m = rig, standoff_m
        self.rejected = 0

    def update(self, t_s, left, right):
        try:
            return per_frame_setpoint(self.rig, left, right, self.standoff_m, t_s=t_s)
        except KeypointError as exc:
            self.rejected += 1
            log.warning("per-frame: frame at t=%s rejected: %s", t_s, exc)
            return None


def rejected_count(model) -> int:
    """How many frames ``model`` (any of :data:`METHODS`) refused as malformed."""
    gate = getattr(model, "gate", None)
    return int(sum(gate.rejected.values())) if gate is not None else int(model.rejected)


def make_method(method: str, rig: StereoRig, standoff_m: float = 2.0, sigma_px: float = 10.0, **config):
    """A fresh estimator of ``method`` (one of :data:`METHODS`) with ``update(t_s, left, right)``."""
    if method == "tracker":
        return Tracker(rig, standoff_m=standoff_m, sigma_px=sigma_px, **config)
    if method == "kalman":
        return KalmanBaseline(rig, standoff_m=standoff_m, sigma_px=sigma_px)
    if method == "per-frame":
        return PerFrameMethod(rig, standoff_m)
    raise ValueError(f"method must be one of {METHODS}, got {method!r}")
