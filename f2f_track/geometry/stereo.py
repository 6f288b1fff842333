"""Both views' detections of a frame: checks, rectification and triangulation.

Input detections are raw (distorted) pixels of each view (see :mod:`f2f_track.keypoints`).
Points are triangulated in the rectified pair, then rotated back into the left (unrectified)
camera's optical frame, metres. Each keypoint gets a :class:`PointStatus`; a point that is
not ``OK`` has NaN coordinates, so a caller that ignores the flags fails loudly instead of
computing with it.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from f2f_track.geometry.rig import StereoRig
from f2f_track.keypoints import KEYPOINTS, N_KEYPOINTS, check_detections

__all__ = ["PointStatus", "StereoPoints", "triangulate", "triangulate_checked", "MAX_EPIPOLAR_RAD", "DEPTH_RANGE_M"]

#: Largest vertical disagreement of one keypoint between the two rectified views, as an angle
#: (rad): 40 px at the 464 px focal length of a 640-px-wide, 69-degree camera, whatever the
#: rig's resolution. It catches mismatched or swapped keypoints, not detector noise: at 10 px
#: per-axis noise on such a camera the difference has a 14 px standard deviation.
MAX_EPIPOLAR_RAD = 40.0 / 464.0
#: Depths (left camera z, metres) outside this range are rejected.
DEPTH_RANGE_M = (0.2, 30.0)


class PointStatus(IntEnum):
    """Why a keypoint could or could not be triangulated (the first failing check)."""

    OK = 0
    MISSING = 1  #: NaN in either view
    BELOW_PCUTOFF = 2  #: likelihood below the cut-off in either view
    OUTSIDE_IMAGE = 3  #: pixel outside the image in either view
    NON_POSITIVE_DISPARITY = 4  #: rectified u_left - u_right <= 0: at or beyond infinity
    EPIPOLAR = 5  #: |v_left - v_right| (rectified) above the threshold
    DEPTH_RANGE = 6  #: depth outside the allowed range


@dataclass(frozen=True)
class StereoPoints:
    """Per-keypoint triangulation of one stereo frame, arrays in :data:`KEYPOINTS` order.

    Attributes
    ----------
    P_cam : ndarray, shape (6, 3)
        Points in the left camera's optical frame, metres; NaN where ``status != OK``.
    status : ndarray of int, shape (6,)
        :class:`PointStatus` values.
    left_ok, right_ok : ndarray of bool, shape (6,)
        Detected, above the cut-off and inside the image in that view (usable monocularly).
    uv_rect_left, uv_rect_right : ndarray, shape (6, 2)
        Rectified pixels; NaN where the view is not usable.
    disparity_px, epipolar_px : ndarray, shape (6,)
        Rectified ``u_L - u_R`` and ``v_L - v_R``; NaN where either view is unusable.
    """

    P_cam: np.ndarray
    status: np.ndarray
    left_ok: np.ndarray
    right_ok: np.ndarray
    uv_rect_left: np.ndarray
    uv_rect_right: np.ndarray
    disparity_px: np.ndarray
    epipolar_px: np.ndarray

    @property
    def valid(self) -> np.ndarray:
        """Boolean (6,): triangulated."""
        return self.status == PointStatus.OK

    def reasons(self) -> list[str]:
        """One ``"keypoint: REASON"`` string per keypoint that is not OK."""
        return [f"{KEYPOINTS[i]}: {PointStatus(s).name}" for i, s in enumerate(self.status) if s != PointStatus.OK]


# plain ints for the per-frame path (an IntEnum member lookup costs about a microsecond)
_OK, _MISSING, _BELOW, _OUTSIDE = (int(s) for s in (PointStatus.OK, PointStatus.MISSING, PointStatus.BELOW_PCUTOFF,
                                                    PointStatus.OUTSIDE_IMAGE))  # fmt: skip
_NON_POSITIVE, _EPIPOLAR, _DEPTH = (int(s) for s in (PointStatus.NON_POSITIVE_DISPARITY, PointStatus.EPIPOLAR,
                                                     PointStatus.DEPTH_RANGE))  # fmt: skip


def _view_status(det: np.ndarray, cam, pcutoff: float) -> np.ndarray:
    """Per keypoint: missing (NaN), below the cut-off, outside the image, or OK (in that order)."""
    status = np.where(cam.in_image(det[:, :2]), _OK, _OUTSIDE)  # NaN is not inside
    status[~(det[:, 2] >= pcutoff)] = _BELOW
    status[np.isnan(det).any(axis=1)] = _MISSING
    return status


def _rectify(cam, det, ok, R, P) -> np.ndarray:
    out = np.full((N_KEYPOINTS, 2), np.nan)
    if ok.any():
        out[ok] = cam.undistort(det[ok, :2], R=R, P=P)
    return out


def triangulate(
    rig: StereoRig,
    left,
    right,
    pcutoff: float = 0.05,
    max_epipolar_px: float | None = None,
    depth_range_m: tuple[float, float] = DEPTH_RANGE_M,
) -> StereoPoints:
    """Triangulate the six keypoints of one stereo frame.

    Parameters
    ----------
    rig : StereoRig
    left, right : array_like, shape (6, 3)
        ``(u_px, v_px, likelihood)`` in raw pixels of each view; NaN rows are not detected.
    pcutoff : float
        Likelihoods below this count as not detected (DeepLabCut's cut-off; the paper used 0.05).
    max_epipolar_px : float, optional
        Largest ``|v_L - v_R|`` in rectified pixels; by default :data:`MAX_EPIPOLAR_RAD` at the
        rig's rectified focal length.
    depth_range_m : (float, float)
        Accepted range of depths along the left optical axis, metres.

    Returns
    -------
    StereoPoints

    Raises
    ------
    KeypointError
        Wrong shape, inf, or likelihood outside [0, 1] (see :func:`check_detections`).
    """
    L, Rd = check_detections(left, "left"), check_detections(right, "right")
    return triangulate_checked(rig, L, Rd, pcutoff, max_epipolar_px, depth_range_m)


def triangulate_checked(
    rig: StereoRig,
    L: np.ndarray,
    Rd: np.ndarray,
    pcutoff: float = 0.05,
    max_epipolar_px: float | None = None,
    depth_range_m: tuple[float, float] = DEPTH_RANGE_M,
) -> StereoPoints:
    """:func:`triangulate` for detections already through :func:`check_detections` (the frame
    gate's output), so the per-frame path checks each array once."""
    if max_epipolar_px is None:
        max_epipolar_px = MAX_EPIPOLAR_RAD * rig.rectification.f_px
    sL, sR = _view_status(L, rig.left, pcutoff), _view_status(Rd, rig.right, pcutoff)
    okL, okR = sL == _OK, sR == _OK
    rect = rig.rectification
    uvL = _rectify(rig.left, L, okL, rect.R1, rect.P1)
    uvR = _rectify(rig.right, Rd, okR, rect.R2, rect.P2)
    status = np.maximum(sL, sR)
    disparity = uvL[:, 0] - uvR[:, 0]
    epipolar = uvL[:, 1] - uvR[:, 1]
    status[okL & okR & ~(disparity > 0)] = _NON_POSITIVE
    status[(status == _OK) & (np.abs(epipolar) > max_epipolar_px)] = _EPIPOLAR
    ok = status == _OK
    f, (cx, cy), B = rect.f_px, rect.P1[:2, 2], rect.baseline_m
    Z = f * B / np.where(ok, disparity, np.nan)  # NaN where not OK
    X_rect = np.stack([(uvL[:, 0] - cx) * Z / f, (0.5 * (uvL[:, 1] + uvR[:, 1]) - cy) * Z / f, Z], axis=1)
    P_cam = X_rect @ rect.R1  # R1^T X_rect, row-wise
    depth = P_cam[:, 2]
    in_range = (depth >= depth_range_m[0]) & (depth <= depth_range_m[1])  # False where NaN
    status[ok & ~in_range] = _DEPTH
    P_cam[~(ok & in_range)] = np.nan
    return StereoPoints(P_cam, status, okL, okR, uvL, uvR, disparity, epipolar)
