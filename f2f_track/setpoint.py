"""From a body pose and shape to the image setpoint s* and the current features s."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from f2f_track.body import facing_pose_and_points
from f2f_track.camera import Camera

__all__ = ["Setpoint", "setpoint"]


class Setpoint(NamedTuple):
    """The body placed facing the camera and projected.

    Attributes
    ----------
    body2cam : ndarray (4, 4)
        The desired (anti-aligned) pose.
    P_cam : ndarray (6, 3)
        The keypoints at that pose, left camera frame, metres.
    norm : ndarray (6, 2)
        Normalised image coordinates ``(X/Z, Y/Z)``.
    px : ndarray (6, 2)
        Raw left-image pixels (distortion applied).
    depth_m : ndarray (6,)
        ``Z`` of each keypoint.
    """

    body2cam: np.ndarray
    P_cam: np.ndarray
    norm: np.ndarray
    px: np.ndarray
    depth_m: np.ndarray


def setpoint(shape_body, camera: Camera, standoff_m: float, anchor: str = "centroid") -> Setpoint:
    """Place the body shape facing ``camera`` at ``standoff_m`` and project it.

    Parameters
    ----------
    shape_body : array_like, shape (6, 3)
        Keypoints in the body frame, metres.
    camera : Camera
        The left camera.
    standoff_m : float
        Distance of the anchor along the optical axis, metres.
    anchor : {"centroid", "nose_bridge"}

    Raises
    ------
    ValueError
        See :func:`f2f_track.body.facing_body2cam`.
    """
    T, P = facing_pose_and_points(shape_body, standoff_m, anchor)
    return Setpoint(T, P, P[:, :2] / P[:, 2:], camera.project(P), P[:, 2].copy())
