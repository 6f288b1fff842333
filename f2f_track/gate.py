"""The gate every streaming method puts a frame through before using it.

A frame is rejected, never raised on, when its timestamp is not finite or does not increase, or
when either detection array is malformed (wrong shape, inf, likelihood outside [0, 1]). Each
rejection is logged at WARNING level with its reason and counted, so a replay can report how
many frames were skipped and why; the stream goes on with the next frame.
"""

from __future__ import annotations

import logging
from collections import Counter
from typing import NamedTuple

import numpy as np

from f2f_track.errors import KeypointError
from f2f_track.keypoints import check_detections

__all__ = ["Frame", "FrameGate"]

log = logging.getLogger(__name__)


class Frame(NamedTuple):
    """A frame that passed the gate: ``t_s`` (s), ``left`` and ``right`` (6, 3) checked copies."""

    t_s: float
    left: np.ndarray
    right: np.ndarray


class FrameGate:
    """Checks frames in arrival order and counts the rejected ones by reason.

    Attributes
    ----------
    rejected : collections.Counter
        Reason -> number of frames rejected for it (``"timestamp not increasing"``,
        ``"timestamp not finite"``, ``"bad detections"``).
    last_t_s : float or None
        Timestamp of the last accepted frame.
    """

    def __init__(self):
        self.rejected: Counter[str] = Counter()
        self.last_t_s: float | None = None

    def reset(self) -> None:
        self.last_t_s = None

    def _reject(self, reason: str, detail: str) -> None:
        self.rejected[reason] += 1
        log.warning("frame rejected (%s): %s", reason, detail)

    def check(self, t_s, left, right) -> Frame | None:
        """The checked frame, or None (logged and counted) when it is rejected."""
        try:
            t = float(t_s)
        except (TypeError, ValueError):
            t = float("nan")
        if not np.isfinite(t):
            self._reject("timestamp not finite", f"t_s = {t_s!r}")
            return None
        if self.last_t_s is not None and t <= self.last_t_s:
            self._reject("timestamp not increasing", f"t_s = {t} after {self.last_t_s}")
            return None
        try:
            frame = Frame(t, check_detections(left, "left"), check_detections(right, "right"))
        except KeypointError as exc:
            self._reject("bad detections", f"t_s = {t}: {exc}")
            return None
        self.last_t_s = t
        return frame
