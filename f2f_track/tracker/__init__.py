"""The probabilistic diver tracker: a fixed-lag factor graph over the diver's body frame and shape.

Unknowns (keys in :mod:`f2f_track.graph.keys`): per frame the left camera's pose in the model
body frame (``camL2model``, Pose3) and the nose bridge (the head moves); per shape epoch the five
torso keypoints (Point3); per track a latent body scale (the torso length). Factors are GTSAM
built-ins evaluated in C++, but for the few anthropometric ratio factors (Python, once per track;
Jacobians tested against numerical derivatives):

- a stereo factor (rectified ``uL, uR, v``) per keypoint usable in both views, a projection
  factor per keypoint usable in one; noise ``sigma_px / likelihood**likelihood_power``, robust;
- constant-velocity motion without velocity variables (the change of the mean twist over three
  consecutive frames), the camera's own motion taken out where it is given;
- torso epochs linked by slow random walks, the head by a per-frame random walk;
- anthropometric priors (ANSUR II): ratios to the torso length, and weakly the torso length;
- a gauge fixed on the shape itself.

Before measurements go in, each view's detections are compared with the prediction (swaps undone,
far ones dropped); after, a mirror test checks the estimated turn against its mirror. Outputs use
the published body frame computed from the estimated shape, so ``body2cam`` means exactly what it
means for :func:`f2f_track.per_frame_setpoint`. See docs/conventions.md and docs/model.md.

The parts, in the order a frame meets them: :mod:`.core` (the :class:`Tracker` and its loop),
:mod:`.config` (settings), :mod:`.camera_motion` (the camera's motion given with each call),
:mod:`.lifecycle` (acquisition, track, loss, the mirror flip's candidate), :mod:`.track` (one
track's state and per-frame steps), :mod:`.association`, :mod:`.builders` (factors),
:mod:`.geometry` (the rig as the graph sees it, pixel noise), :mod:`.init` (a track from a
window of frames), :mod:`.readout` (the estimate), :mod:`.mirror` (the turn against its mirror),
:mod:`.history` (for the batch solution), :mod:`.control` (the tracker's IBVS law),
:mod:`.state` (the small named types and what outlives a track).
"""

from f2f_track.tracker.config import (
    GatingConfig,
    IBVSConfig,
    LifecycleConfig,
    MirrorConfig,
    MotionConfig,
    NoiseConfig,
    ShapeConfig,
    SmootherConfig,
    TrackerConfig,
)
from f2f_track.tracker.core import Tracker
from f2f_track.tracker.geometry import pose_adjoint

__all__ = [
    "Tracker",
    "TrackerConfig",
    "NoiseConfig",
    "SmootherConfig",
    "MotionConfig",
    "ShapeConfig",
    "GatingConfig",
    "LifecycleConfig",
    "MirrorConfig",
    "IBVSConfig",
    "pose_adjoint",
]
