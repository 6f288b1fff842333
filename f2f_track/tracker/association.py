"""Detections against the prediction: undo left/right label swaps, drop the far ones."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from f2f_track.keypoints import KEYPOINTS, LEFT_HIP, LEFT_SHOULDER, RIGHT_HIP, RIGHT_SHOULDER, detected_mask

__all__ = ["Association", "associate", "PAIRS"]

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
