"""Noise models built from named sigmas (the only place they are made).

Pose sigmas are in GTSAM's Pose3 tangent order: rotation first (rad), then translation (m).
"""

from __future__ import annotations

import gtsam
import numpy as np

__all__ = [
    "twist_change",
    "twist_change_whitener",
    "robust",
    "stereo_px",
    "mono_px",
    "pose_random_walk",
    "motion_whiteners",
    "point_random_walk",
    "diagonal",
    "isotropic",
]


def robust(base: gtsam.noiseModel.Base, kernel: str, k: float) -> gtsam.noiseModel.Base:
    """Wrap ``base`` in a robust kernel: ``"huber"``, ``"cauchy"`` or ``"none"``; ``k`` in sigmas."""
    if kernel == "none":
        return base
    est = {"huber": gtsam.noiseModel.mEstimator.Huber, "cauchy": gtsam.noiseModel.mEstimator.Cauchy}[kernel]
    return gtsam.noiseModel.Robust.Create(est.Create(k), base)


def stereo_px(sigma_px: float) -> gtsam.noiseModel.Base:
    """Stereo measurement (uL, uR, v): v is the mean of both views, so its sigma is sigma/sqrt(2)."""
    return gtsam.noiseModel.Diagonal.Sigmas(np.array([sigma_px, sigma_px, sigma_px / np.sqrt(2.0)]))


def mono_px(sigma_px: float) -> gtsam.noiseModel.Base:
    return gtsam.noiseModel.Isotropic.Sigma(2, sigma_px)


def pose_random_walk(rot_sigma_rad: float, trans_sigma_m: float, adjoint: np.ndarray, extra_cov=None
                     ) -> gtsam.noiseModel.Base:  # fmt: skip
    """Relative-pose noise of the camera in the body frame, for body motion of the given sigmas.

    The diver turns about its own origin and translates: noise ``diag(rot, rot, rot, t, t, t)``
    in the body frame, mapped into the camera pose's tangent space by ``adjoint``
    (``Ad(camL2model^-1)``), so a turn of the diver is not mistaken for a large translation.
    ``extra_cov`` (6, 6), rotation first: added in that tangent (the camera motion's own).
    """
    cov_body = np.diag(np.r_[np.full(3, rot_sigma_rad**2), np.full(3, trans_sigma_m**2)])
    cov = adjoint @ cov_body @ adjoint.T + np.eye(6) * 1e-12
    if extra_cov is not None:
        cov = cov + extra_cov
    return gtsam.noiseModel.Gaussian.Covariance(cov)


def twist_change(rot_accel: float, trans_accel: float, adjoint: np.ndarray, dt1: float, dt2: float
                 ) -> gtsam.noiseModel.Base:  # fmt: skip
    """Noise of the change of mean twist between two consecutive intervals ``dt1``, ``dt2``
    under white acceleration of the diver (rotation rad/s^2, translation m/s^2 per sqrt(Hz),
    about and along its body axes): ``S (dt1 + dt2) / 3``, mapped into the camera pose's tangent
    by ``adjoint``. Rotation first."""
    S = np.diag(np.r_[np.full(3, rot_accel**2), np.full(3, trans_accel**2)])
    cov = adjoint @ S @ adjoint.T * (dt1 + dt2) / 3.0 + np.eye(6) * 1e-12
    return gtsam.noiseModel.Gaussian.Covariance(cov)


def twist_change_whitener(rot_accel: float, trans_accel: float, adjoint_inv: np.ndarray, dt1: float, dt2: float,
                          extra1=None, extra2=None) -> np.ndarray:  # fmt: skip
    """The whitening matrix W (6, 6) of :func:`twist_change`'s noise, ``W.T @ W = cov^-1``, in
    closed form: ``S^-1/2 adjoint^-1 / sqrt((dt1 + dt2) / 3)``. ``adjoint_inv`` is the inverse of
    that function's ``adjoint`` (``Ad(camL2model)``: camera-pose tangent -> body tangent). The
    tracker builds one per frame; going through a Gaussian noise model costs a Cholesky
    factorisation and an inverse more.

    ``extra1``, ``extra2`` (6, 6), rotation first, camera-pose tangent: the covariances of the
    camera's own motion over the two intervals, when it was taken out of the residual; they
    enter as ``extra / dt**2`` (to first order the residual's error is the motion's, over dt),
    and W is then the inverse Cholesky factor of the sum."""
    root = np.sqrt(3.0 / (dt1 + dt2))
    inv_sigma = np.array([1.0 / rot_accel] * 3 + [1.0 / trans_accel] * 3) * root
    W = inv_sigma[:, None] * np.asarray(adjoint_inv, dtype=np.float64)
    if extra1 is None and extra2 is None:
        return W
    Winv = np.linalg.inv(W)
    cov = Winv @ Winv.T
    for extra, dt in ((extra1, dt1), (extra2, dt2)):
        if extra is not None:
            cov = cov + np.asarray(extra, dtype=np.float64) / dt**2
    return np.linalg.inv(np.linalg.cholesky(cov))


_JITTER = np.eye(6) * 1e-12


def motion_whiteners(rot_accel: float, trans_accel: float, adjoint: np.ndarray, dt1: float, dt2: float, extra1,
                     extra2, slow_rot_sigma_rad: float, slow_trans_sigma_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Both whitening matrices of a second-difference factor that carries the slow-diver prior,
    in one batched Cholesky and inverse: :func:`twist_change_whitener` with both extras and
    the slow-diver prior's (:func:`pose_random_walk`'s covariance with ``extra2``, whitened).
    ``adjoint`` is ``Ad(camL2model^-1)``."""
    k = (dt1 + dt2) / 3.0
    diag = np.array([[rot_accel**2 * k] * 3 + [trans_accel**2 * k] * 3,
                     [slow_rot_sigma_rad**2] * 3 + [slow_trans_sigma_m**2] * 3])  # fmt: skip
    covs = (adjoint * diag[:, None, :]) @ adjoint.T + _JITTER  # both at once, (2, 6, 6)
    if extra1 is not None:
        covs[0] += np.asarray(extra1) / dt1**2
    covs[0] += np.asarray(extra2) / dt2**2
    covs[1] += extra2
    W = np.linalg.inv(np.linalg.cholesky(covs))
    return W[0], W[1]


def point_random_walk(sigma_m: float) -> gtsam.noiseModel.Base:
    return gtsam.noiseModel.Isotropic.Sigma(3, sigma_m)


def covariance(cov) -> gtsam.noiseModel.Base:
    return gtsam.noiseModel.Gaussian.Covariance(np.asarray(cov, dtype=np.float64))


def diagonal(sigmas) -> gtsam.noiseModel.Base:
    return gtsam.noiseModel.Diagonal.Sigmas(np.asarray(sigmas, dtype=np.float64))


def isotropic(dim: int, sigma: float) -> gtsam.noiseModel.Base:
    return gtsam.noiseModel.Isotropic.Sigma(dim, sigma)
