"""A track's life: acquired, initialising, tracking or coasting, lost, and acquired again.

The tracker is in one of two states, held in one place (``Tracker``'s state):

- an :class:`Acquisition`: no track; usable frames are kept until they cover
  ``init_window_s``, then solved in one batch (:func:`f2f_track.tracker.init.start_track`). Each
  frame meanwhile answers the last estimate, held, as ``lost`` (None before the first);
- a :class:`~f2f_track.tracker.track.Track`, whose frames are ``initializing`` for
  ``initializing_s`` after it began, then ``tracking`` where measurements were used and
  ``coasting`` where none were (:func:`measured_status`).

The transitions (:class:`Transition`, counted in ``Tracker.stats``):

==================  =====================================  =================================
from                when                                   to
==================  =====================================  =================================
acquisition         the window is covered                  a new track (learned shape kept)
track               ``lost_after_s`` without measurements  acquisition (learned shape kept)
track               the clock jumps, the solver fails      acquisition (learned shape kept)
track               the mirror test backs the mirror turn  a candidate track from the recent
                                                           frames: committed (shape of the
                                                           template), or discarded where the
                                                           frames fit the estimated turn better
==================  =====================================  =================================
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

from f2f_track.gate import Frame
from f2f_track.geometry.stereo import StereoPoints
from f2f_track.motion import CameraMotion, MotionAccumulator
from f2f_track.tracker.config import LifecycleConfig
from f2f_track.tracker.state import CameraStep, KeptFrame

__all__ = ["Transition", "Acquisition", "measured_status", "is_lost", "flip_ready", "flip_window"]


class Transition(enum.Enum):
    """Why a tracker's state changed; each value is its counter's name in ``Tracker.stats``."""

    INITIALIZED = "initializations"
    LOST = "lost"
    CLOCK_RESTART = "clock_restarts"
    SOLVER_FAILURE = "solver_failures"
    MIRROR_FLIP = "mirror_flips"
    MIRROR_FLIP_REFUSED = "mirror_flips_refused"


def _unknown_motion() -> MotionAccumulator:
    acc = MotionAccumulator()
    acc.reset(known=False)
    return acc


@dataclass
class Acquisition:
    """No track yet: the usable frames of the last ``2 init_window_s``, each with the camera's
    motion since the one kept before it (accumulated over the frames in between)."""

    frames: list[KeptFrame] = field(default_factory=list)
    motion: MotionAccumulator = field(default_factory=_unknown_motion)

    def add(self, frame: Frame, points: StereoPoints, motion: CameraMotion | None, cfg: LifecycleConfig) -> None:
        """Take a frame (kept where ``min_init_points`` keypoints triangulated) and its motion."""
        self.motion.add(motion)
        if points.valid.sum() >= cfg.min_init_points:
            self.frames.append(KeptFrame(frame, points, CameraStep.of(self.motion.take())))
        while self.frames and frame.t_s - self.frames[0].frame.t_s > 2 * cfg.init_window_s:
            self.frames.pop(0)

    def ready(self, t_s: float, cfg: LifecycleConfig) -> bool:
        """At least two frames kept, ``init_window_s`` apart."""
        span = t_s - self.frames[0].frame.t_s if self.frames else 0.0
        return len(self.frames) >= 2 and span >= cfg.init_window_s


def measured_status(t_s: float, n_measurements: int, init_t: float, cfg: LifecycleConfig) -> str:
    """A track's status at a frame with ``n_measurements`` factors of the images."""
    if not n_measurements:
        return "coasting"
    return "initializing" if t_s - init_t < cfg.initializing_s else "tracking"


def is_lost(t_s: float, last_measured_t: float, cfg: LifecycleConfig) -> bool:
    """``lost_after_s`` or more since the track's last measurements."""
    return t_s - last_measured_t >= cfg.lost_after_s


def flip_ready(recent: list[KeptFrame], frame: Frame) -> bool:
    """A flip is solved on the kept frames ending with this one; where this frame is not kept
    (too few keypoints) but others are, it waits for the next that is, so that the mirrored turn
    is compared with the estimated one rather than taken blind."""
    return len(recent) < 2 or recent[-1].frame is frame


def flip_window(recent: list[KeptFrame]) -> list[KeptFrame]:
    """The frames a flip re-initialises from: the recent ones, the first without its motion."""
    return [kept if n else kept._replace(motion=None) for n, kept in enumerate(recent)]
