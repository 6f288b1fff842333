"""GTSAM keys of the tracker's variables (the only place they are made).

- ``pose(i)``: ``camL2model`` of frame i, the left camera's pose in the model body frame (Pose3).
- ``landmark(e, k)``: torso keypoint k (1..5) of shape epoch e in the model body frame (Point3).
- ``head(i)``: the nose bridge at frame i in the model body frame (Point3): the head moves.
- ``scale(e)``: the latent body scale of epoch e, the torso length in metres (1-vector).

The *model* body frame is the gauge the graph happens to use; outputs are re-expressed in the
published body frame defined by the estimated shape (see :mod:`f2f_track.tracker`).
"""

from __future__ import annotations

from gtsam.symbol_shorthand import H, L, S, X

from f2f_track.keypoints import N_KEYPOINTS

__all__ = ["pose", "landmark", "head", "scale"]


def pose(i: int) -> int:
    return X(i)


def landmark(epoch: int, k: int) -> int:
    return L(epoch * N_KEYPOINTS + k)


def head(i: int) -> int:
    return H(i)


def scale(epoch: int) -> int:
    return S(epoch)
