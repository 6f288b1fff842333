"""The diver's body frame (the seed paper's), its anti-aligned pose and the image setpoint.

Body frame (docs/conventions.md): z is the *alignment vector*, the normalised mean of
``(ls - lh) x (n - lh)`` and ``(n - rh) x (rs - rh)`` (n = neck), normal to the torso, out of the
chest; y points from the centroid of the six keypoints toward the hip midpoint, made orthogonal
to z (z is kept exact); x = y x z (toward the diver's right); origin = the centroid.

Facing the camera means ``z_body . z_cam = -1, x_body . x_cam = -1, y_body . y_cam = 1``, i.e.
the rotation part of ``body2cam`` is Ry(pi) = diag(-1, 1, -1).
"""

from __future__ import annotations

import math

import numpy as np

from f2f_track.errors import GeometryError, KeypointError
from f2f_track.keypoints import LEFT_HIP, LEFT_SHOULDER, N_KEYPOINTS, NECK, NOSE_BRIDGE, RIGHT_HIP, RIGHT_SHOULDER

__all__ = [
    "FACING_ROTATION",
    "alignment_vector",
    "body_frame",
    "anti_alignment",
    "anti_alignment_kabsch",
    "kabsch",
    "facing_body2cam",
    "facing_pose_and_points",
    "check_standoff",
    "transform_points",
    "invert_transform",
]

#: Rotation part of ``body2cam`` for a body that faces the camera upright: Ry(pi).
FACING_ROTATION = np.diag([-1.0, 1.0, -1.0])
FACING_ROTATION.setflags(write=False)
_FACING_DIAGONAL = np.diagonal(FACING_ROTATION)  # it is diagonal
_DEGENERATE = 1e-9  # m^2 (cross products) and m (hip offset): below this the frame is undefined


def cross(a, b) -> np.ndarray:
    """Cross product of two 3-vectors (np.cross costs ~20 us a call; this ~1.5 us)."""
    return np.array(_cross(a, b))


def _points(P) -> np.ndarray:
    P = np.asarray(P, dtype=np.float64)
    if P.shape != (N_KEYPOINTS, 3):
        raise KeypointError(f"expected six 3-D keypoints of shape (6, 3), got {P.shape}")
    if not np.isfinite(P).all():
        bad = np.argwhere(~np.isfinite(P))
        raise KeypointError(f"keypoint {bad[0][0]} is not finite: {P[bad[0][0]].tolist()}")
    return P


def alignment_vector(P) -> np.ndarray:
    """Unit torso normal out of the chest, shape (3,), in the frame of ``P`` (6, 3).

    Raises
    ------
    KeypointError
        Non-finite points, or a degenerate torso (the two cross products cancel).
    """
    return np.array(_alignment(_points(P).tolist()))


# The frame is a few dozen multiply-adds on six points: in Python floats that is a few
# microseconds, in numpy calls on 3-vectors ten times more (the tracker builds one per frame).
def _sub(a, b) -> tuple[float, float, float]:
    return a[0] - b[0], a[1] - b[1], a[2] - b[2]


def _cross(a, b) -> tuple[float, float, float]:
    return a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]


def _alignment(P: list) -> tuple[float, float, float]:
    n, ls, rs, lh, rh = P[NECK], P[LEFT_SHOULDER], P[RIGHT_SHOULDER], P[LEFT_HIP], P[RIGHT_HIP]
    c1, c2 = _cross(_sub(ls, lh), _sub(n, lh)), _cross(_sub(n, rh), _sub(rs, rh))
    m = (0.5 * (c1[0] + c2[0]), 0.5 * (c1[1] + c2[1]), 0.5 * (c1[2] + c2[2]))
    norm = math.sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2])
    if norm < _DEGENERATE:
        raise KeypointError(f"degenerate torso: the cross products cancel (|mean| = {norm:.3g} m^2)")
    return m[0] / norm, m[1] / norm, m[2] / norm


def body_frame(P) -> np.ndarray:
    """The body frame of six keypoints ``P`` (6, 3), as a 4x4 ``body2X`` (X = the frame of P).

    Raises
    ------
    KeypointError
        Non-finite points or a degenerate configuration (hip direction parallel to z).

    Examples
    --------
    >>> import numpy as np
    >>> P = np.array([[0, -.7, .1], [0, -.5, 0], [-.2, -.45, 0], [.2, -.45, 0],
    ...               [-.15, .05, 0], [.15, .05, 0]], float)  # chest toward +z, head up (-y)
    >>> np.round(body_frame(P)[:3, :3], 6).tolist()
    [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    """
    Pl = _points(P).tolist()
    z = _alignment(Pl)
    o = tuple(sum(p[k] for p in Pl) / N_KEYPOINTS for k in range(3))
    lh, rh = Pl[LEFT_HIP], Pl[RIGHT_HIP]
    y = tuple(0.5 * (lh[k] + rh[k]) - o[k] for k in range(3))
    yz = y[0] * z[0] + y[1] * z[1] + y[2] * z[2]
    y = (y[0] - yz * z[0], y[1] - yz * z[1], y[2] - yz * z[2])
    norm = math.sqrt(y[0] * y[0] + y[1] * y[1] + y[2] * y[2])
    if norm < _DEGENERATE:
        raise KeypointError("degenerate torso: the hip midpoint lies on the alignment vector through the centroid")
    y = (y[0] / norm, y[1] / norm, y[2] / norm)
    x = _cross(y, z)
    return np.array([[x[0], y[0], z[0], o[0]], [x[1], y[1], z[1], o[1]], [x[2], y[2], z[2], o[2]],
                     [0.0, 0.0, 0.0, 1.0]])  # fmt: skip


def kabsch(A, B) -> np.ndarray:
    """Rotation R minimising ``sum_i |R a_i - b_i|^2`` (rows of A, B: (N, 3), already centred)."""
    H = np.asarray(A, dtype=np.float64).T @ np.asarray(B, dtype=np.float64)
    U, _, Vt = np.linalg.svd(H)
    d = np.sign(np.linalg.det(Vt.T @ U.T))
    return Vt.T @ np.diag([1.0, 1.0, d]) @ U.T


def anti_alignment_kabsch(R_body2cam) -> np.ndarray:
    """The paper's way: Kabsch of the body axes onto the camera axes, then Ry(pi).

    Returns the camera-frame rotation that turns the observed body (about its origin) to face the
    camera: ``R_anti @ R_body2cam == FACING_ROTATION``.
    """
    axes_cam = np.asarray(R_body2cam, dtype=np.float64).T  # rows: x_b, y_b, z_b in camera frame
    return FACING_ROTATION @ kabsch(axes_cam, np.eye(3))


def anti_alignment(R_body2cam) -> np.ndarray:
    """Closed form of :func:`anti_alignment_kabsch`: ``Ry(pi) R_body2cam^T``."""
    return FACING_ROTATION @ np.asarray(R_body2cam, dtype=np.float64).T


def facing_body2cam(P_body, standoff_m: float, anchor: str = "centroid") -> np.ndarray:
    """``body2cam`` of the body placed facing the camera at ``standoff_m`` on the optical axis.

    Parameters
    ----------
    P_body : array_like, shape (6, 3)
        The keypoints in the body frame, metres.
    standoff_m : float
        Distance along the optical axis of the anchor point, metres.
    anchor : {"centroid", "nose_bridge"}
        Which point sits on the optical axis: the body-frame origin (the keypoints' centroid) or
        the nose bridge.

    Raises
    ------
    ValueError
        Non-positive or non-finite standoff, or unknown anchor.
    GeometryError
        The standoff puts a keypoint of this shape at or behind the camera.
    """
    return facing_pose_and_points(P_body, standoff_m, anchor)[0]


def facing_pose_and_points(P_body, standoff_m: float, anchor: str = "centroid") -> tuple[np.ndarray, np.ndarray]:
    """:func:`facing_body2cam` and the keypoints at that pose (6, 3), camera frame, metres."""
    P_body = _points(P_body)
    check_standoff(standoff_m)
    if anchor not in ("centroid", "nose_bridge"):
        raise ValueError(f"anchor must be 'centroid' or 'nose_bridge', got {anchor!r}")
    T = np.eye(4)
    T[:3, :3] = FACING_ROTATION
    offset = FACING_ROTATION @ P_body[NOSE_BRIDGE] if anchor == "nose_bridge" else 0.0
    T[:3, 3] = np.array([0.0, 0.0, standoff_m]) - offset
    P_cam = P_body * _FACING_DIAGONAL + T[:3, 3]  # FACING_ROTATION @ p, row-wise
    if (P_cam[:, 2] <= 0.0).any():
        raise GeometryError(f"standoff_m = {standoff_m} m puts keypoints of this shape at or behind the camera")
    return T, P_cam


def check_standoff(standoff_m: float) -> float:
    """Return ``standoff_m`` as float; ValueError unless it is a positive, finite distance."""
    if not (np.isfinite(standoff_m) and standoff_m > 0):
        raise ValueError(f"standoff_m must be a positive distance in metres, got {standoff_m}")
    return float(standoff_m)


def transform_points(T, P) -> np.ndarray:
    """Apply a 4x4 transform to points (N, 3)."""
    T = np.asarray(T, dtype=np.float64)
    return np.asarray(P, dtype=np.float64) @ T[:3, :3].T + T[:3, 3]


def invert_transform(T) -> np.ndarray:
    """Inverse of a 4x4 rigid transform."""
    T = np.asarray(T, dtype=np.float64)
    out = np.eye(4)
    out[:3, :3] = T[:3, :3].T
    out[:3, 3] = -T[:3, :3].T @ T[:3, 3]
    return out
