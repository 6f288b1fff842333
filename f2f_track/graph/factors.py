"""The one custom factor: an anthropometric ratio prior on two keypoints and the body scale.

Residual ``r = (|L_i - L_j| / s - rho) / sigma_rho``: the distance between two keypoints of
the shape, relative to the latent scale ``s`` (the torso length, metres), against the ANSUR II
ratio ``rho`` and its spread. Scale-free, so a diver larger or smaller than average is not
pulled toward the average size. One factor per ratio per shape epoch (a handful a second), so
the cost of a Python factor does not matter here.
"""

from __future__ import annotations

import gtsam
import numpy as np

__all__ = ["ratio_error", "ratio_factor", "torso_scale_factor", "second_difference_error", "second_difference_factor"]


def ratio_error(Li, Lj, s, rho: float, sigma: float):
    """Residual (1,) and Jacobians wrt ``Li`` (1, 3), ``Lj`` (1, 3) and ``s`` (1, 1)."""
    d_vec = np.asarray(Li) - np.asarray(Lj)
    d = float(np.linalg.norm(d_vec))
    u = d_vec / max(d, 1e-12)
    r = np.array([(d / s - rho) / sigma])
    J_i = (u / (s * sigma))[None, :]
    return r, J_i, -J_i, np.array([[-d / (s * s * sigma)]])


def ratio_factor(key_i: int, key_j: int, key_s: int, rho: float, sigma: float) -> gtsam.CustomFactor:
    """``|L_i - L_j| / s ~ N(rho, sigma^2)`` as a unit-noise CustomFactor."""

    def error(this: gtsam.CustomFactor, values: gtsam.Values, jacobians):
        r, J_i, J_j, J_s = ratio_error(
            values.atPoint3(key_i), values.atPoint3(key_j), values.atVector(key_s)[0], rho, sigma
        )
        if jacobians is not None:
            jacobians[0], jacobians[1], jacobians[2] = J_i, J_j, J_s
        return r

    return gtsam.CustomFactor(gtsam.noiseModel.Unit.Create(1), [key_i, key_j, key_s], error)


def torso_scale_factor(
    key_neck: int, key_lh: int, key_rh: int, key_s: int, rho: float, sigma: float
) -> gtsam.CustomFactor:
    """``|neck - hip midpoint| / s ~ N(rho, sigma^2)``: ties the latent scale to the torso."""

    def error(this: gtsam.CustomFactor, values: gtsam.Values, jacobians):
        lh, rh = values.atPoint3(key_lh), values.atPoint3(key_rh)
        r, J_n, J_m, J_s = ratio_error(
            values.atPoint3(key_neck), 0.5 * (lh + rh), values.atVector(key_s)[0], rho, sigma
        )
        if jacobians is not None:
            jacobians[0], jacobians[1], jacobians[2], jacobians[3] = J_n, 0.5 * J_m, 0.5 * J_m, J_s
        return r

    return gtsam.CustomFactor(gtsam.noiseModel.Unit.Create(1), [key_neck, key_lh, key_rh, key_s], error)


def second_difference_error(X0: gtsam.Pose3, X1: gtsam.Pose3, X2: gtsam.Pose3, dt1: float, dt2: float):
    """Residual (6,) ``Log(X1^-1 X2) / dt2 - Log(X0^-1 X1) / dt1`` (the change of the mean twist
    between two consecutive intervals, rotation first) and its Jacobians wrt X0, X1, X2."""
    H = [np.zeros((6, 6), order="F") for _ in range(6)]
    a = gtsam.Pose3.Logmap(X0.between(X1, H[0], H[1]), H[2])
    b = gtsam.Pose3.Logmap(X1.between(X2, H[3], H[4]), H[5])
    r = b / dt2 - a / dt1
    J0 = -(H[2] @ H[0]) / dt1
    J1 = (H[5] @ H[3]) / dt2 - (H[2] @ H[1]) / dt1
    J2 = (H[5] @ H[4]) / dt2
    return r, J0, J1, J2


def second_difference_factor(keys3: tuple[int, int, int], poses: tuple, dts: tuple[float, float],
                             whiten: np.ndarray) -> gtsam.LinearContainerFactor:  # fmt: skip
    """A constant-velocity prior on three consecutive poses without velocity variables: the
    change of mean twist, :func:`second_difference_error`, linearised at ``poses`` (their current
    estimates) and held as a GTSAM ``LinearContainerFactor``, so iSAM2 evaluates it in C++
    (a Python CustomFactor costs ~100x more, and more again for every value in the graph: the
    wrapper copies the Values into each call). Re-linearised by GTSAM to first order about that
    point; the relative motions it sees are a frame's, small, so the first order holds.
    ``whiten`` (6, 6): ``W.T @ W`` is the residual's information matrix
    (:func:`f2f_track.graph.noise.twist_change_whitener`)."""
    r, *J = second_difference_error(*poses, *dts)
    A = [whiten @ j for j in J]
    b = -(whiten @ r)
    lin = gtsam.JacobianFactor(keys3[0], A[0], keys3[1], A[1], keys3[2], A[2], b, gtsam.noiseModel.Unit.Create(6))
    point = gtsam.Values()
    for k, X in zip(keys3, poses, strict=True):
        point.insert(k, X)
    return gtsam.LinearContainerFactor(lin, point)
