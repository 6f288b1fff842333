"""The gate every streaming method puts a frame through before using it.

A frame is rejected, never raised on, when its timestamp is not a usable time (see
:class:`FrameGate`: not finite, out of range, too close to the last, a jump the next frame does
not confirm), or when either detection array is malformed (wrong shape, inf, likelihood outside
[0, 1]). Each rejection is logged at WARNING level with its reason and counted, so a replay can
report how many frames were skipped and why; the stream goes on with the next frame.
"""

from __future__ import annotations

import logging
from collections import Counter
from typing import NamedTuple

import numpy as np

from f2f_track.errors import KeypointError
from f2f_track.keypoints import check_detections

__all__ = ["Frame", "FrameGate", "MAX_ABS_T_S"]

log = logging.getLogger(__name__)


#: Timestamps are seconds; beyond this magnitude (3,000 years) one is not a time in seconds (a
#: clock in nanoseconds, a corrupt field) and every interval computed from it would overflow.
MAX_ABS_T_S = 1e11


class Frame(NamedTuple):
    """A frame that passed the gate: ``t_s`` (s), ``left`` and ``right`` (6, 3) checked copies;
    ``restart``: the clock jumped (:class:`FrameGate`), the method starts its track again."""

    t_s: float
    left: np.ndarray
    right: np.ndarray
    restart: bool = False


class FrameGate:
    """Checks frames in arrival order and counts the rejected ones by reason.

    - A timestamp that is not a finite number of seconds within ``MAX_ABS_T_S`` (any type: an
      int too large for a float, a string, None) is rejected, never raised on.
    - A frame less than ``min_interval_s`` after the last one is skipped (``"timestamp too
      close"``): two frames a millisecond apart carry no motion information and would make the
      motion prior singular.
    - A frame earlier than the last, or more than ``max_jump_s`` after it, does not fit the
      clock. It is held back (``"timestamp jump"``); if the next frame follows it (increasing,
      within ``max_jump_s``), the clock really moved: that next frame is accepted with
      ``restart`` set (``restarts`` counts them) and the method starts its track again. Otherwise
      the odd frame was a glitch and is dropped, and the stream goes on from the old clock. A
      single corrupt timestamp therefore costs one frame, and a real jump (a resumed recording,
      a clock reset) two, never the rest of the stream.

    Attributes
    ----------
    rejected : collections.Counter
        Reason -> number of frames rejected for it (``"timestamp not finite"``, ``"timestamp out
        of range"``, ``"timestamp too close"``, ``"timestamp jump"``, ``"bad detections"``).
    restarts : int
        Clock jumps confirmed by the frame after them.
    last_t_s : float or None
        Timestamp of the last accepted frame.
    """

    def __init__(self, min_interval_s: float = 0.002, max_jump_s: float = 60.0):
        if not (0.0 <= min_interval_s < max_jump_s):
            raise ValueError(f"need 0 <= min_interval_s < max_jump_s, got {min_interval_s}, {max_jump_s}")
        self.min_interval_s, self.max_jump_s = float(min_interval_s), float(max_jump_s)
        self.rejected: Counter[str] = Counter()
        self.restarts = 0
        self.last_t_s: float | None = None
        self._held_t_s: float | None = None

    def reset(self) -> None:
        self.last_t_s = None
        self._held_t_s = None

    def _reject(self, reason: str, detail: str) -> None:
        self.rejected[reason] += 1
        log.warning("frame rejected (%s): %s", reason, detail)

    def _fits(self, t: float, after: float) -> bool:
        return self.min_interval_s <= t - after <= self.max_jump_s

    def check(self, t_s, left, right) -> Frame | None:
        """The checked frame, or None (logged and counted) when it is rejected."""
        try:
            t = float(t_s)
        except (TypeError, ValueError, OverflowError):
            t = float("nan")
        if not np.isfinite(t):
            self._reject("timestamp not finite", f"t_s = {t_s!r:.60}")
            return None
        if abs(t) > MAX_ABS_T_S:
            self._reject("timestamp out of range", f"t_s = {t:g} s (more than {MAX_ABS_T_S:g} s)")
            return None
        restart = False
        if self.last_t_s is not None and not self._fits(t, self.last_t_s):
            held, self._held_t_s = self._held_t_s, None
            if 0.0 <= t - self.last_t_s < self.min_interval_s:
                self._reject("timestamp too close", f"t_s = {t} only {t - self.last_t_s:.2g} s after {self.last_t_s}")
                return None
            if held is None or not self._fits(t, held):
                self._held_t_s = t
                self._reject("timestamp jump", f"t_s = {t} after {self.last_t_s}; kept if the next frame follows it")
                return None
            restart = True
        try:
            frame = Frame(t, check_detections(left, "left"), check_detections(right, "right"), restart)
        except KeypointError as exc:
            self._reject("bad detections", f"t_s = {t}: {exc}")
            return None
        if restart:
            self.restarts += 1
            log.warning("t=%.3f s: the clock jumped from %.3f s; the track starts again", t, self.last_t_s)
        self.last_t_s, self._held_t_s = t, None
        return frame
