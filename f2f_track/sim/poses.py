"""The canonical diver poses relative to the camera, as ``body2cam`` rotations.

Columns are the body axes in the left camera frame (x right, y down, z forward); body x points
to the diver's right, y from the chest centroid toward the hips, z out of the chest.
"""

from __future__ import annotations

import numpy as np

__all__ = ["CANONICAL_POSES", "canonical_body2cam", "axis_rotation"]


def _axes(x, y, z) -> np.ndarray:
    R = np.column_stack([x, y, z]).astype(np.float64)
    R.setflags(write=False)
    return R


_C45 = float(np.sqrt(0.5))
#: name -> rotation of ``body2cam``.
CANONICAL_POSES: dict[str, np.ndarray] = {
    # upright: head up (body y = +y_cam)
    "upright_facing": _axes((-1, 0, 0), (0, 1, 0), (0, 0, -1)),
    "upright_away": _axes((1, 0, 0), (0, 1, 0), (0, 0, 1)),
    # inverted: head down
    "inverted_facing": _axes((1, 0, 0), (0, -1, 0), (0, 0, -1)),
    "inverted_away": _axes((-1, 0, 0), (0, -1, 0), (0, 0, 1)),
    # prone: horizontal, chest down; facing = head toward the camera
    "prone_facing": _axes((-1, 0, 0), (0, 0, 1), (0, 1, 0)),
    "prone_away": _axes((1, 0, 0), (0, 0, -1), (0, 1, 0)),
    # half-way between upright facing and prone head-on: the chest faces the camera 45 degrees
    # from below, the hips further away than the shoulders
    "prone_oblique": _axes((-1, 0, 0), (0, _C45, _C45), (0, _C45, -_C45)),
    # side-on: upright, chest toward +x_cam (the diver's right side toward the camera)
    "side_on": _axes((0, 0, -1), (0, 1, 0), (1, 0, 0)),
}


def canonical_body2cam(name: str, distance_m: float) -> np.ndarray:
    """4x4 ``body2cam`` of a canonical pose with the body origin on the optical axis."""
    if name not in CANONICAL_POSES:
        raise ValueError(f"unknown pose {name!r}; expected one of {tuple(CANONICAL_POSES)}")
    T = np.eye(4)
    T[:3, :3] = CANONICAL_POSES[name]
    T[2, 3] = distance_m
    return T


def axis_rotation(axis: int, angle_rad: float) -> np.ndarray:
    """3x3 rotation by ``angle_rad`` about coordinate axis 0 (x), 1 (y) or 2 (z), right-handed."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    R = np.eye(3)
    R[i, i] = R[j, j] = c
    R[i, j], R[j, i] = -s, s
    return R
