"""The published per-frame method (Kutzke, Wariar, Sattar, arXiv 2401.04320): the baseline.

Each frame on its own: triangulate the six keypoints, attach the body frame, turn it to face
the camera at the standoff distance, project. No output unless all six keypoints are usable
in both views.
"""

from __future__ import annotations

import logging

from f2f_track.errors import GeometryError, KeypointError
from f2f_track.estimate import Estimate
from f2f_track.geometry.body import body_frame, check_standoff, invert_transform, transform_points
from f2f_track.geometry.rig import StereoRig
from f2f_track.geometry.stereo import DEPTH_RANGE_M, triangulate_checked
from f2f_track.ibvs.setpoint import setpoint
from f2f_track.keypoints import check_detections

__all__ = ["per_frame_setpoint"]

log = logging.getLogger(__name__)


def per_frame_setpoint(
    rig: StereoRig,
    left,
    right,
    standoff_m: float = 2.0,
    pcutoff: float = 0.05,
    *,
    t_s: float = 0.0,
    anchor: str = "centroid",
    max_epipolar_px: float | None = None,
    depth_range_m: tuple[float, float] = DEPTH_RANGE_M,
) -> Estimate | None:
    """The paper's setpoint from one stereo frame.

    Parameters
    ----------
    rig : StereoRig
    left, right : array_like, shape (6, 3)
        ``(u_px, v_px, likelihood)`` per keypoint in raw pixels of each view; a NaN row or a
        likelihood below ``pcutoff`` means not detected.
    standoff_m : float
        Desired distance of the body origin (or nose bridge) along the optical axis, metres.
    pcutoff : float
        Likelihood cut-off.
    t_s : float
        Timestamp copied into the estimate, seconds.
    anchor : {"centroid", "nose_bridge"}
        Which point of the body is put on the optical axis.
    max_epipolar_px, depth_range_m
        Triangulation gates, see :func:`f2f_track.geometry.stereo.triangulate` (the epipolar gate scales
        with the rig's focal length by default).

    Returns
    -------
    Estimate or None
        None when any keypoint is unusable in either view, the torso is degenerate, or the
        triangulated body is too large to place at the standoff (the reason is logged at DEBUG
        level). ``covariance`` is None.

    Raises
    ------
    KeypointError
        Malformed detection arrays (shape, inf, likelihood outside [0, 1]), naming the index.
    ValueError
        A standoff that is not a positive distance.
    """
    check_standoff(standoff_m)
    left, right = check_detections(left, "left"), check_detections(right, "right")
    pts = triangulate_checked(rig, left, right, pcutoff, max_epipolar_px, depth_range_m)
    if not pts.valid.all():
        log.debug("t=%.3f s: no per-frame estimate (%s)", t_s, ", ".join(pts.reasons()))
        return None
    try:
        body2cam = body_frame(pts.P_cam)
    except KeypointError as exc:
        log.debug("t=%.3f s: no per-frame estimate (%s)", t_s, exc)
        return None
    shape_body = transform_points(invert_transform(body2cam), pts.P_cam)
    try:
        sp = setpoint(shape_body, rig.left, standoff_m, anchor)
    except GeometryError as exc:  # a wildly wrong depth makes a body too large to place
        log.debug("t=%.3f s: no per-frame estimate (%s)", t_s, exc)
        return None
    features = left[:, :2]
    return Estimate(
        t_s=t_s, status="tracking", body2cam=body2cam, shape_body=shape_body,
        setpoint_px=sp.px, setpoint_norm=sp.norm, setpoint_depth_m=sp.depth_m,
        features_px=features, depth_m=pts.P_cam[:, 2], covariance=None,
    )  # fmt: skip
