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

__all__ = ["ratio_error", "ratio_factor", "torso_scale_factor", "constant_velocity_error", "constant_velocity_factor"]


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


def constant_velocity_error(Xa: gtsam.Pose3, Va, Xb: gtsam.Pose3, Vb, dt: float):
    """Residual (12,) of the constant-velocity model and its Jacobians wrt Xa, Va, Xb, Vb.

    ``Log(Xa^-1 Xb) = Va dt`` (the relative motion in Xa's tangent, rotation first) and
    ``Vb = Va``. Defining the model in the tangent space keeps the Python factor to two GTSAM
    calls; it is zero exactly when ``Xb = Xa Exp(Va dt)``.
    """
    H_a, H_b, H_log = (np.zeros((6, 6), order="F") for _ in range(3))
    log = gtsam.Pose3.Logmap(Xa.between(Xb, H_a, H_b), H_log)
    Va, Vb = np.asarray(Va), np.asarray(Vb)
    r = np.empty(12)
    r[:6], r[6:] = log - Va * dt, Vb - Va
    J_Xa, J_Xb = np.zeros((12, 6)), np.zeros((12, 6))
    J_Xa[:6], J_Xb[:6] = H_log @ H_a, H_log @ H_b
    return r, J_Xa, _J_VA * dt + _J_VA_VEL, J_Xb, _J_VB


_J_VA = np.vstack([-np.eye(6), np.zeros((6, 6))])
_J_VA_VEL = np.vstack([np.zeros((6, 6)), -np.eye(6)])
_J_VB = np.vstack([np.zeros((6, 6)), np.eye(6)])


def constant_velocity_factor(
    key_xa: int, key_va: int, key_xb: int, key_vb: int, dt: float, model: gtsam.noiseModel.Base
) -> gtsam.CustomFactor:
    """Constant-velocity motion between two frames ``dt`` seconds apart (one factor per frame)."""

    def error(this: gtsam.CustomFactor, values: gtsam.Values, jacobians):
        r, *J = constant_velocity_error(
            values.atPose3(key_xa), values.atVector(key_va), values.atPose3(key_xb), values.atVector(key_vb), dt
        )
        if jacobians is not None:
            for n in range(4):
                jacobians[n] = J[n]
        return r

    return gtsam.CustomFactor(model, [key_xa, key_va, key_xb, key_vb], error)
