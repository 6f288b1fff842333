"""The six torso keypoints, their order, and conversions from other detectors' outputs.

Every per-keypoint array in the public API is ordered as :data:`KEYPOINTS` (see
docs/conventions.md). A detection array has shape (6, 3): ``(u_px, v_px, likelihood)`` in raw
(distorted) image pixels, pixel centres at integer coordinates, origin at the top-left pixel's
centre. A row with any NaN, or a likelihood below the cut-off, means "not detected".
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from f2f_track.errors import KeypointError

__all__ = [
    "KEYPOINTS",
    "N_KEYPOINTS",
    "NOSE_BRIDGE",
    "NECK",
    "LEFT_SHOULDER",
    "RIGHT_SHOULDER",
    "LEFT_HIP",
    "RIGHT_HIP",
    "COCO17_NAMES",
    "BodypartMap",
    "COCO17_MAP",
    "check_detections",
    "detected_mask",
]

KEYPOINTS: tuple[str, ...] = (
    "nose_bridge",
    "neck",
    "left_shoulder",
    "right_shoulder",
    "left_hip",
    "right_hip",
)
N_KEYPOINTS = len(KEYPOINTS)
NOSE_BRIDGE, NECK, LEFT_SHOULDER, RIGHT_SHOULDER, LEFT_HIP, RIGHT_HIP = range(N_KEYPOINTS)

#: COCO-17 keypoint names in COCO's order.
COCO17_NAMES: tuple[str, ...] = (
    "nose", "left_eye", "right_eye", "left_ear", "right_ear",
    "left_shoulder", "right_shoulder", "left_elbow", "right_elbow",
    "left_wrist", "right_wrist", "left_hip", "right_hip",
    "left_knee", "right_knee", "left_ankle", "right_ankle",
)  # fmt: skip


def check_detections(detections, name: str = "detections") -> np.ndarray:
    """Convert and check one view's detections.

    Parameters
    ----------
    detections : array_like, shape (6, 3)
        ``(u_px, v_px, likelihood)`` per keypoint in :data:`KEYPOINTS` order, raw image pixels.
        A row containing NaN means "not detected".
    name : str
        How the array is called in error messages (``"left"``, ``"right"``).

    Returns
    -------
    numpy.ndarray, shape (6, 3), float64
        A new array; the input is never modified.

    Raises
    ------
    KeypointError
        Wrong shape, a non-numeric value, an infinite value, or a likelihood outside [0, 1];
        the message names the offending index, e.g. ``left[2, 0]``.

    Examples
    --------
    >>> import numpy as np
    >>> check_detections(np.zeros((6, 3))).shape
    (6, 3)
    """
    try:
        arr = np.array(detections, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as exc:  # OverflowError: an integer beyond a float
        raise KeypointError(f"{name}: expected numbers of shape (6, 3), got {exc}") from None
    if arr.shape != (N_KEYPOINTS, 3):
        raise KeypointError(f"{name}: expected shape (6, 3) (u_px, v_px, likelihood), got {arr.shape}")
    inf = np.isinf(arr)
    if inf.any():
        i, j = np.argwhere(inf)[0]
        raise KeypointError(f"{name}[{i}, {j}] ({KEYPOINTS[i]}) is {arr[i, j]}: values must be finite or NaN")
    lik = arr[:, 2]
    out = (lik < 0.0) | (lik > 1.0)  # False where NaN
    if out.any():
        i = np.flatnonzero(out)[0]
        raise KeypointError(f"{name}[{i}, 2] ({KEYPOINTS[i]}): likelihood {lik[i]} is outside [0, 1]")
    return arr


def detected_mask(detections: np.ndarray, pcutoff: float) -> np.ndarray:
    """Boolean (6,) mask of keypoints with no NaN and likelihood >= ``pcutoff``."""
    finite = ~np.isnan(detections).any(axis=1)
    return finite & (detections[:, 2] >= pcutoff)  # a NaN likelihood compares False


class BodypartMap:
    """Maps another detector's bodyparts onto :data:`KEYPOINTS`.

    Parameters
    ----------
    mapping : Mapping[str, str | Sequence[str]]
        ``{bodypart_name: keypoint}`` (or a sequence of keypoints, when one bodypart feeds
        several). Several bodyparts mapped to one keypoint are averaged in pixels; the combined
        likelihood is the smallest of theirs, so the keypoint counts as detected only when all
        of its parts are. Keypoints no bodypart maps to are reported as not detected.
    names : Sequence[str]
        The detector's bodypart names, in the order of its output rows.

    Raises
    ------
    KeypointError
        A mapped name is not among ``names``, or a target is not one of :data:`KEYPOINTS`.

    Examples
    --------
    >>> m = BodypartMap({"head": "nose_bridge", "neck": "neck"}, names=["head", "neck", "tail"])
    >>> m.apply([[10, 20, 0.9], [30, 40, 0.8], [0, 0, 1.0]])[:2].tolist()
    [[10.0, 20.0, 0.9], [30.0, 40.0, 0.8]]
    """

    def __init__(self, mapping: Mapping[str, str | Sequence[str]], names: Sequence[str]):
        self.names = tuple(names)
        index = {n: i for i, n in enumerate(self.names)}
        sources: list[list[int]] = [[] for _ in KEYPOINTS]
        for part, targets in mapping.items():
            if part not in index:
                raise KeypointError(f"bodypart {part!r} is not among the detector's names {self.names}")
            listed = isinstance(targets, list | tuple) and all(isinstance(t, str) for t in targets)
            if not (isinstance(targets, str) or listed):
                raise KeypointError(f"bodypart {part!r} maps to {targets!r}: expected a keypoint name or a list")
            for target in (targets,) if isinstance(targets, str) else tuple(targets):
                if target not in KEYPOINTS:
                    raise KeypointError(f"bodypart {part!r} maps to {target!r}, not one of {KEYPOINTS}")
                sources[KEYPOINTS.index(target)].append(index[part])
        self.sources = tuple(tuple(s) for s in sources)

    def apply(self, parts) -> np.ndarray:
        """Convert one view's bodypart rows, shape (len(names), 3), into a (6, 3) detection array."""
        arr = np.asarray(parts, dtype=np.float64)
        if arr.shape != (len(self.names), 3):
            raise KeypointError(f"expected shape ({len(self.names)}, 3) for bodyparts {self.names}, got {arr.shape}")
        out = np.full((N_KEYPOINTS, 3), np.nan)
        for k, src in enumerate(self.sources):
            if src and not np.isnan(arr[list(src)]).any():
                out[k, :2] = arr[list(src), :2].mean(axis=0)
                out[k, 2] = arr[list(src), 2].min()
        return check_detections(out, "mapped")


#: COCO-17 onto KEYPOINTS: nose bridge = eye midpoint, neck = shoulder midpoint.
COCO17_MAP = BodypartMap(
    {
        "left_eye": "nose_bridge",
        "right_eye": "nose_bridge",
        "left_shoulder": ("left_shoulder", "neck"),
        "right_shoulder": ("right_shoulder", "neck"),
        "left_hip": "left_hip",
        "right_hip": "right_hip",
    },
    names=COCO17_NAMES,
)
