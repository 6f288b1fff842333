"""Image-based visual servoing on point features (Chaumette & Hutchinson 2006; ViSP's vpServo).

Features are normalised left-camera coordinates ``s = (x, y)`` with depth ``Z > 0``, stacked
keypoint by keypoint as ``(x0, y0, x1, y1, ...)``. The camera twist is
``v = (vx, vy, vz, wx, wy, wz)`` in the left optical frame (m/s, rad/s), the velocity of the
camera relative to a static scene. Control law: ``e = s - s*``, ``v = -gain * pinv(L) e``.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from f2f_track.estimate import Estimate
from f2f_track.geometry.camera import Camera

__all__ = ["AXES", "interaction_matrix", "ibvs_twist", "IBVSCommand", "ibvs_command", "INTERACTIONS"]

#: Names of the twist components, in order.
AXES = ("vx", "vy", "vz", "wx", "wy", "wz")
#: Which depths and features build the interaction matrix.
INTERACTIONS = ("current", "desired", "mean")


def _checked(xy, Z, name: str) -> tuple[np.ndarray, np.ndarray]:
    xy = np.asarray(xy, dtype=np.float64)
    Z = np.asarray(Z, dtype=np.float64)
    if xy.ndim != 2 or xy.shape[1] != 2 or Z.shape != (len(xy),):
        raise ValueError(f"{name}: expected features (N, 2) and depths (N,), got {xy.shape} and {Z.shape}")
    bad = np.flatnonzero(~np.isfinite(xy).all(axis=1) | ~np.isfinite(Z) | (Z <= 0))
    if bad.size:
        i = bad[0]
        raise ValueError(f"{name}[{i}]: feature {xy[i].tolist()} with depth {Z[i]} (need finite values, Z > 0)")
    return xy, Z


def interaction_matrix(xy, Z) -> np.ndarray:
    """Stacked point interaction matrices, shape (2N, 6), so that ``ds/dt = L v``.

    Parameters
    ----------
    xy : array_like, shape (N, 2)
        Normalised coordinates.
    Z : array_like, shape (N,)
        Depths, metres, > 0.

    Raises
    ------
    ValueError
        Shapes that do not match, non-finite values, or a depth <= 0 (names the index).
    """
    xy, Z = _checked(xy, Z, "features")
    x, y, iz = xy[:, 0], xy[:, 1], 1.0 / Z
    L = np.empty((2 * len(x), 6))
    L[0::2] = np.column_stack([-iz, np.zeros_like(x), x * iz, x * y, -(1 + x * x), y])
    L[1::2] = np.column_stack([np.zeros_like(x), -iz, y * iz, 1 + y * y, -x * y, -x])
    return L


def ibvs_twist(xy, Z, xy_star, Z_star, gain: float = 0.5, interaction: str = "mean", dof=None):
    """The IBVS camera twist (6,) driving features ``xy`` to ``xy_star``.

    Parameters
    ----------
    xy, Z : array_like, shapes (N, 2), (N,)
        Current features and depths.
    xy_star, Z_star : array_like, shapes (N, 2), (N,)
        Desired features and depths.
    gain : float
        lambda, 1/s, > 0.
    interaction : {"current", "desired", "mean"}
        Build L from the current features and depths, the desired ones, or the mean of both
        matrices.
    dof : sequence of bool, shape (6,), optional
        Actuated axes of :data:`AXES` (default all). Columns of the others are dropped and their
        twist components are 0 (ViSP's ``setCameraDoF``).

    Returns
    -------
    (twist, error, L) : ndarray (6,), ndarray (2N,), ndarray (2N, 6)

    Raises
    ------
    ValueError
        Bad features or depths, an unknown ``interaction``, a non-positive gain, or too few
        points for the actuated axes (at least 4 for 6 axes, else 2N >= the number of axes).
    """
    xy, Z = _checked(xy, Z, "features")
    xy_star, Z_star = _checked(xy_star, Z_star, "setpoint")
    if xy.shape != xy_star.shape:
        raise ValueError(f"features {xy.shape} and setpoint {xy_star.shape} differ in shape")
    if interaction not in INTERACTIONS:
        raise ValueError(f"interaction must be one of {INTERACTIONS}, got {interaction!r}")
    if not (np.isfinite(gain) and gain > 0):
        raise ValueError(f"gain must be positive (1/s), got {gain}")
    mask = np.ones(6, dtype=bool) if dof is None else np.asarray(dof, dtype=bool)
    if mask.shape != (6,) or not mask.any():
        raise ValueError(f"dof must be 6 booleans over {AXES} with at least one True, got {dof!r}")
    n_dof = int(mask.sum())
    if len(xy) < (4 if n_dof == 6 else (n_dof + 1) // 2):
        raise ValueError(f"{len(xy)} points are too few to servo {n_dof} axes")
    if interaction == "current":
        L = interaction_matrix(xy, Z)
    elif interaction == "desired":
        L = interaction_matrix(xy_star, Z_star)
    else:
        L = 0.5 * (interaction_matrix(xy, Z) + interaction_matrix(xy_star, Z_star))
    error = (xy - xy_star).reshape(-1)
    twist = np.zeros(6)
    twist[mask] = -gain * (np.linalg.pinv(L[:, mask]) @ error)
    return twist, error, L


class IBVSCommand(NamedTuple):
    """One control step: ``twist`` (6,) of :data:`AXES`, ``error`` (12,) = s - s*, ``L`` (12, 6)."""

    twist: np.ndarray
    error: np.ndarray
    L: np.ndarray


def ibvs_command(estimate: Estimate, camera: Camera, gain: float = 0.5, interaction: str = "mean", dof=None,
                 setpoint=None):  # fmt: skip
    """IBVS inputs of an :class:`~f2f_track.Estimate`: its six features against its setpoint.

    ``features_px`` are undistorted through ``camera`` (the left camera); depths are the
    estimate's ``depth_m`` and ``setpoint_depth_m``, or those of ``setpoint`` (a
    :class:`~f2f_track.ibvs.setpoint.Setpoint`) where one is given instead of the estimate's. See
    :func:`ibvs_twist` for the rest.
    """
    xy = camera.undistort(estimate.features_px)
    norm, depth = (estimate.setpoint_norm, estimate.setpoint_depth_m) if setpoint is None else (setpoint.norm,
                                                                                                  setpoint.depth_m)
    twist, error, L = ibvs_twist(xy, estimate.depth_m, norm, depth, gain, interaction, dof)
    return IBVSCommand(twist, error, L)
