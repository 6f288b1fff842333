"""What the tracker remembers beyond one track, and the small named types its parts pass.

Each piece of state has one owner: the :class:`~f2f_track.tracker.Tracker` owns the lifecycle
(an :class:`~f2f_track.tracker.lifecycle.Acquisition` or a :class:`~f2f_track.tracker.track.Track`),
the :class:`ShapeMemory` and the :class:`KeyCounter`; a track owns its smoother and estimates.
The model frame (``camL2model`` poses, landmark coordinates) is the gauge of docs/model.md.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import gtsam
import numpy as np

from f2f_track.anthropometry import RatioPrior
from f2f_track.estimate import Estimate
from f2f_track.gate import Frame
from f2f_track.geometry.rig import StereoRig
from f2f_track.geometry.stereo import StereoPoints
from f2f_track.motion import CameraMotion
from f2f_track.tracker.config import TrackerConfig
from f2f_track.tracker.geometry import PixelNoise, RectifiedGeometry

__all__ = ["TrackModel", "FrameRef", "CameraStep", "KeptFrame", "KeyCounter", "ShapeMemory"]


class TrackModel(NamedTuple):
    """What a track is solved with, fixed for the tracker's life: the settings, the rig and its
    rectified geometry, the pixel noise models, the survey's ratio priors and mean shape."""

    config: TrackerConfig
    rig: StereoRig
    geo: RectifiedGeometry
    pixel_noise: PixelNoise
    ratios: tuple[RatioPrior, ...]
    survey_shape: np.ndarray


class FrameRef(NamedTuple):
    """A frame of a track: its pose index ``i`` (:func:`f2f_track.graph.keys.pose`) and time."""

    i: int
    t_s: float


class CameraStep(NamedTuple):
    """The left camera's motion over one interval as the factors take it: ``cam2prevcam`` and its
    ``covariance`` (6, 6), rotation first (:mod:`f2f_track.motion`)."""

    cam2prevcam: gtsam.Pose3
    covariance: np.ndarray

    @classmethod
    def of(cls, motion: CameraMotion | None) -> CameraStep | None:
        return None if motion is None else cls(gtsam.Pose3(motion.cam2prevcam), motion.covariance)


class KeptFrame(NamedTuple):
    """A frame kept to (re)initialise from: the gated frame, its triangulation, and the camera's
    motion since the kept frame before it (None: unknown, or the first)."""

    frame: Frame
    points: StereoPoints
    motion: CameraStep | None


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
    lost track is re-acquired with them. Cleared by :meth:`Tracker.reset` and when a mirror flip
    is committed (the shape was learned in the mirrored turn)."""

    learned: np.ndarray | None = None
    last_estimate: Estimate | None = None
