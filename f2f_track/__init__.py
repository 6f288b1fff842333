"""f2f_track: bring an underwater robot face to face with a scuba diver.

Conventions (frames, units, keypoint order, pixel spaces, covariance order): docs/conventions.md.
"""

from f2f_track.baselines.per_frame import per_frame_setpoint
from f2f_track.errors import (
    CalibrationError,
    DetectorError,
    F2FError,
    GeometryError,
    KeypointError,
    LogFormatError,
    OutputError,
)
from f2f_track.estimate import COVARIANCE_ORDER, STATUSES, Estimate
from f2f_track.geometry.camera import Camera
from f2f_track.geometry.rig import StereoRig
from f2f_track.geometry.stereo import PointStatus, StereoPoints, triangulate
from f2f_track.ibvs import IBVSCommand, ibvs_command, ibvs_twist, interaction_matrix
from f2f_track.io import load_rig, save_rig
from f2f_track.keypoints import COCO17_MAP, KEYPOINTS, BodypartMap
from f2f_track.tracker import Tracker, TrackerConfig

__version__ = "0.1.0"

__all__ = [
    "KEYPOINTS",
    "COCO17_MAP",
    "COVARIANCE_ORDER",
    "STATUSES",
    "BodypartMap",
    "Camera",
    "StereoRig",
    "load_rig",
    "save_rig",
    "Estimate",
    "PointStatus",
    "StereoPoints",
    "triangulate",
    "per_frame_setpoint",
    "Tracker",
    "TrackerConfig",
    "IBVSCommand",
    "ibvs_command",
    "ibvs_twist",
    "interaction_matrix",
    "F2FError",
    "CalibrationError",
    "KeypointError",
    "GeometryError",
    "LogFormatError",
    "DetectorError",
    "OutputError",
]
