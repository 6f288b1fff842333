"""Detections against the prediction: undo left/right label swaps, drop the far ones; and the
detections outside the image, which are not used."""

from __future__ import annotations

import logging
from typing import NamedTuple

import gtsam
import numpy as np

from f2f_track.geometry.body import transform_points
from f2f_track.geometry.rig import StereoRig
from f2f_track.keypoints import KEYPOINTS, LEFT_HIP, LEFT_SHOULDER, RIGHT_HIP, RIGHT_SHOULDER, detected_mask
from f2f_track.tracker.config import TrackerConfig

__all__ = ["Association", "ViewsAssociation", "associate", "associate_views", "count_outside_image", "PAIRS", "VIEWS"]

log = logging.getLogger("f2f_track.tracker")

#: The views of a stereo frame, in the order their detections come.
VIEWS = ("left", "right")

#: The left/right pairs a detector can swap.
PAIRS = {"shoulders": (LEFT_SHOULDER, RIGHT_SHOULDER), "hips": (LEFT_HIP, RIGHT_HIP)}


class Association(NamedTuple):
    """``detections`` (6, 3) corrected (swaps undone, far ones NaN); ``flags`` such as
    ``"swap:left:shoulders"`` or ``"outlier:right:neck"``; counts of each."""

    detections: np.ndarray
    flags: tuple[str, ...]
    swaps: int
    outliers: int


def associate(view: str, detections: np.ndarray, predicted_px: np.ndarray, gate_px: float, swap_ratio: float,
              pcutoff: float) -> Association:  # fmt: skip
    """One view's detections (6, 3) against the predicted pixels (6, 2) of the same keypoints.

    A pair is swapped back when the swapped assignment costs less than ``swap_ratio`` of the
    given one (summed pixel distances); then a detection farther than ``gate_px`` from its own
    prediction is dropped. Detections below ``pcutoff`` or NaN are left as they are. The input
    is not modified.
    """
    det = np.array(detections, dtype=np.float64)
    usable = detected_mask(det, pcutoff)
    # D[j, k]: detection j to prediction k, pixels
    D = np.hypot(det[:, None, 0] - predicted_px[None, :, 0], det[:, None, 1] - predicted_px[None, :, 1])
    flags, swaps = [], 0
    for pair_name, (a, b) in PAIRS.items():
        if usable[a] and usable[b] and D[a, b] + D[b, a] < swap_ratio * (D[a, a] + D[b, b]):
            det[[a, b]] = det[[b, a]]
            D[[a, b]] = D[[b, a]]
            flags.append(f"swap:{view}:{pair_name}")
            swaps += 1
    far = usable & (np.diagonal(D) > gate_px)
    flags += [f"outlier:{view}:{KEYPOINTS[k]}" for k in np.flatnonzero(far)]
    det[far] = np.nan
    return Association(det, tuple(flags), swaps, int(far.sum()))


class ViewsAssociation(NamedTuple):
    """Both views' :class:`Association`: the corrected detections and their flags and counts."""

    left: np.ndarray
    right: np.ndarray
    flags: tuple[str, ...]
    swaps: int
    outliers: int


def associate_views(cfg: TrackerConfig, rig: StereoRig, f_raw_px: float, since_measured_s: float,
                    predicted_camL2model: gtsam.Pose3, landmarks: np.ndarray, left: np.ndarray, right: np.ndarray
                    ) -> ViewsAssociation:  # fmt: skip
    """Each view's detections against the predicted keypoints: ``landmarks`` (6, 3, model frame)
    seen from ``predicted_camL2model``. The gate is ``gate_rad``, grown by ``gate_growth_rad_per_s``
    for each second ``since_measured_s`` without measurements, at ``f_raw_px``."""
    g = cfg.gating
    gate_px = (g.gate_rad + g.gate_growth_rad_per_s * since_measured_s) * f_raw_px
    P_cam = transform_points(predicted_camL2model.inverse().matrix(), landmarks)
    predicted = (rig.left.project(P_cam), rig.right.project(P_cam @ rig.R.T + rig.T))
    out, flags, swaps, outliers = [], [], 0, 0
    for view, det, pred in zip(VIEWS, (left, right), predicted, strict=True):
        a = associate(view, det, pred, gate_px, g.swap_ratio, cfg.noise.pcutoff)
        out.append(a.detections)
        flags += a.flags
        swaps, outliers = swaps + a.swaps, outliers + a.outliers
    return ViewsAssociation(out[0], out[1], tuple(flags), swaps, outliers)


def count_outside_image(rig: StereoRig, t_s: float, left: np.ndarray, right: np.ndarray) -> int:
    """How many detections fall outside their image (logged): a detector never answers there,
    so they point at a mismatched rig or a corrupt log."""
    n = 0
    for view, det, cam in zip(VIEWS, (left, right), (rig.left, rig.right), strict=True):
        outside = ~(cam.in_image(det[:, :2]) | np.isnan(det[:, :2]).any(axis=1))
        if outside.any():
            n += int(outside.sum())
            log.info("t=%.3f s: %s view: %s outside the image, not used", t_s, view,
                     ", ".join(KEYPOINTS[k] for k in np.flatnonzero(outside)))  # fmt: skip
    return n
