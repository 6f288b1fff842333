"""From a body frame and shape to the image setpoint s* and the current features s."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from f2f_track.errors import GeometryError
from f2f_track.geometry.body import FACING_ROTATION, facing_pose_and_points
from f2f_track.geometry.camera import Camera
from f2f_track.keypoints import NOSE_BRIDGE

__all__ = ["Setpoint", "setpoint", "held_setpoint"]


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
        See :func:`f2f_track.geometry.body.facing_body2cam`.
    """
    T, P = facing_pose_and_points(shape_body, standoff_m, anchor)
    return Setpoint(T, P, P[:, :2] / P[:, 2:], camera.project(P), P[:, 2].copy())


def held_setpoint(shape_body, R_body2cam, camera: Camera, standoff_m: float, anchor: str = "centroid") -> Setpoint:
    """The body kept at its current orientation ``R_body2cam`` (3, 3), only brought to the
    standoff on the optical axis and projected: servoing on it approaches and centres without
    turning (what a controller does while the turn is ambiguous).

    Raises
    ------
    ValueError, GeometryError
        As :func:`setpoint`.
    """
    facing, _ = facing_pose_and_points(shape_body, standoff_m, anchor)
    shape_body = np.asarray(shape_body, dtype=np.float64)
    R = np.asarray(R_body2cam, dtype=np.float64)
    # the facing pose's anchor offset, re-done for the held orientation
    origin = facing[:3, 3] + FACING_ROTATION @ shape_body[NOSE_BRIDGE] - R @ shape_body[NOSE_BRIDGE] \
        if anchor == "nose_bridge" else facing[:3, 3]
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, origin
    P = shape_body @ R.T + origin
    if (P[:, 2] <= 0.0).any():
        raise GeometryError(f"standoff_m = {standoff_m} m puts keypoints of this shape at or behind the camera")
    return Setpoint(T, P, P[:, :2] / P[:, 2:], camera.project(P), P[:, 2].copy())
