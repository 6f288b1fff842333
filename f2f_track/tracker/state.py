"""What the tracker remembers: the per-track state (a new one on every reset or loss), the
learned shape that outlives a track, and the key allocator that outlives both.

The model frame (``camL2model`` poses, landmark coordinates) is the gauge of docs/tracker.md.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import gtsam
import numpy as np

from f2f_track.estimate import Estimate
from f2f_track.graph.smoother import BlockFixedLagSmoother
from f2f_track.motion import MotionAccumulator
from f2f_track.tracker.config import TrackerConfig
from f2f_track.tracker.mirror import MirrorTest

__all__ = ["TrackState", "ShapeMemory", "KeyCounter", "new_track"]


@dataclass
class KeyCounter:
    """Frame and shape-epoch numbers, unique over the tracker's life (the history keeps every
    key, so a new track must not reuse its predecessor's)."""

    frames: int = 0
    epochs: int = 0

    def next_frame(self) -> int:
        self.frames += 1
        return self.frames - 1

    def next_epoch(self) -> int:
        self.epochs += 1
        return self.epochs - 1


@dataclass
class ShapeMemory:
    """The body shape learned by the last track (body frame, (6, 3)) and its last estimate: a
    lost track is re-acquired with them. Cleared by :meth:`Tracker.reset` and when the mirror
    test finds the track in the mirrored turn (its shape was learned there)."""

    learned: np.ndarray | None = None
    last_estimate: Estimate | None = None


@dataclass
class TrackState:
    """One track, from its initialisation window to its loss. All poses ``camL2model``."""

    smoother: BlockFixedLagSmoother
    mirror: MirrorTest
    initialized: bool = False
    pose: gtsam.Pose3 | None = None  # the latest frame's
    pose_before: gtsam.Pose3 | None = None  # the one before, as estimated with it
    velocity: np.ndarray = field(default_factory=lambda: np.zeros(6))  # the diver's twist seen from the camera, /s
    prev: tuple[int, float] | None = None  # (i, t_s) of the frame before the last
    last: tuple[int, float] | None = None  # (i, t_s) of the last frame
    landmarks: np.ndarray | None = None  # (6, 3) the current epoch's, model frame
    scale: float = 1.0
    epoch: int = -1
    epoch_t: float | None = None
    init_t: float | None = None
    last_measured_t: float | None = None
    # (frame, triangulation, camera motion since the previous buffered frame or None)
    init_buffer: list = field(default_factory=list)
    init_motion: MotionAccumulator = field(default_factory=lambda: _known_accumulator(False))
    stamp_scale: tuple[int, float] | None = None
    prediction: tuple[tuple[float, int | None], gtsam.Pose3] | None = None
    motion_last: tuple | None = None  # the camera's motion over the last interval (Pose3, covariance)
    mirror_frames: int = 0
    accel_scale: float = 1.0  # the motion prior's accelerations, times the configured ones
    motion_factors: list = field(default_factory=list)  # the latest second-difference factors
    # the last init_window_s of used frames, (frame, triangulation, camera motion from the one before)
    recent: list = field(default_factory=list)


def _known_accumulator(known: bool) -> MotionAccumulator:
    acc = MotionAccumulator()
    acc.reset(known=known)
    return acc


def new_track(config: TrackerConfig) -> TrackState:
    """A fresh track with its own smoother and mirror test."""
    sm = config.smoother
    return TrackState(
        smoother=BlockFixedLagSmoother(sm.lag_s, sm.block_s, sm.relinearize_threshold),
        mirror=MirrorTest(config.mirror),
    )
