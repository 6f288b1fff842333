"""SE(3) exponential and logarithm for camera twists, in the IBVS order.

A twist here is ``(vx, vy, vz, wx, wy, wz)``: linear first (m/s or m), then angular (rad/s or
rad), the velocity of a frame in its own axes, as :mod:`f2f_track.ibvs` uses it. GTSAM's Pose3
tangent is the other way round (rotation first); :func:`to_gtsam_order` converts, in one place.
"""

from __future__ import annotations

import numpy as np

__all__ = ["exp_twist", "log_twist", "to_gtsam_order", "skew", "so3_exp", "pose_adjoint", "twist_to_vehicle"]

_SMALL = 1e-9


def skew(w) -> np.ndarray:
    """The 3x3 matrix of ``w x .``."""
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def so3_exp(w) -> np.ndarray:
    """The rotation ``Exp(w)`` (3, 3) of a rotation vector ``w`` (rad)."""
    return _left_jacobian(np.asarray(w, dtype=np.float64))[0]


def _left_jacobian(w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rotation ``Exp(w)`` and SO(3)'s left Jacobian ``V`` at ``w``."""
    theta = float(np.linalg.norm(w))
    W = skew(w)
    if theta < _SMALL:
        return np.eye(3) + W, np.eye(3) + 0.5 * W
    a, b = np.sin(theta) / theta, (1.0 - np.cos(theta)) / theta**2
    c = (theta - np.sin(theta)) / theta**3
    return np.eye(3) + a * W + b * W @ W, np.eye(3) + b * W + c * W @ W


def exp_twist(twist, dt_s: float = 1.0) -> np.ndarray:
    """The 4x4 motion of a frame moving with ``twist`` (linear first, its own axes) for
    ``dt_s`` seconds.

    >>> T = exp_twist([0.1, 0.0, 0.0, 0.0, 0.0, 0.2], 2.0)
    >>> np.allclose(log_twist(T), [0.2, 0.0, 0.0, 0.0, 0.0, 0.4])
    True
    """
    xi = np.asarray(twist, dtype=np.float64) * dt_s
    R, V = _left_jacobian(xi[3:])
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, V @ xi[:3]
    return T


def log_twist(T) -> np.ndarray:
    """The twist (6,) (linear first) with ``exp_twist(twist, 1) == T`` for a 4x4 rigid ``T``
    whose rotation angle is below pi."""
    T = np.asarray(T, dtype=np.float64)
    R = T[:3, :3]
    c = np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0)
    theta = float(np.arccos(c))
    if theta < 1e-6:
        w = 0.5 * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    else:
        w = theta / (2.0 * np.sin(theta)) * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    _, V = _left_jacobian(w)
    return np.r_[np.linalg.solve(V, T[:3, 3]), w]


def to_gtsam_order(xi) -> np.ndarray:
    """A 6-vector or 6x6 matrix from linear-first to GTSAM's rotation-first order (its own
    inverse)."""
    a = np.asarray(xi, dtype=np.float64)
    perm = np.r_[3, 4, 5, 0, 1, 2]
    return a[perm] if a.ndim == 1 else a[np.ix_(perm, perm)]


def pose_adjoint(T) -> np.ndarray:
    """GTSAM's ``Pose3(T).AdjointMap()`` (6, 6), **rotation first**, from a 4x4 transform:
    ``[[R, 0], [[t]x R, R]]``."""
    T = np.asarray(T, dtype=np.float64)
    R, t = T[:3, :3], T[:3, 3]
    out = np.zeros((6, 6))
    out[:3, :3] = out[3:, 3:] = R
    out[3:, :3] = skew(t) @ R
    return out


def twist_to_vehicle(twist_cam, cam2vehicle) -> np.ndarray:
    """A camera twist ``(v, w)`` (left optical frame) as the twist of the vehicle that carries the
    camera (``cam2vehicle`` maps camera into vehicle coordinates) and moves it so."""
    R, t = cam2vehicle[:3, :3], cam2vehicle[:3, 3]
    w = R @ twist_cam[3:]
    return np.r_[R @ twist_cam[:3] - np.cross(w, t), w]
