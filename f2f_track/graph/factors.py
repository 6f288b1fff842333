"""The custom factors.

- The anthropometric ratio prior on two keypoints and the body scale: residual
  ``r = (|L_i - L_j| / s - rho) / sigma_rho``, the distance between two keypoints of the shape,
  relative to the latent scale ``s`` (the torso length, metres), against the ANSUR II ratio
  ``rho`` and its spread. Scale-free, so a diver larger or smaller than average is not pulled
  toward the average size.
- The torso's bilateral symmetry (:func:`symmetry_error`): what stereo at a few metres hardly
  sees (how far each shoulder and hip is in front of the other) follows from what the images
  see well.
- The second difference of three poses (the constant-velocity motion prior).

The shape factors come once per track or per shape epoch (a few a second), so the cost of a
Python factor does not matter there.
"""

from __future__ import annotations

import gtsam
import numpy as np

__all__ = [
    "relative_twist",
    "ratio_error",
    "ratio_factor",
    "torso_scale_factor",
    "symmetry_error",
    "symmetry_factor",
    "second_difference_error",
    "second_difference_factor",
]


def ratio_error(Li, Lj, s, rho: float, sigma: float):
    """Residual (1,) and Jacobians wrt ``Li`` (1, 3), ``Lj`` (1, 3) and ``s`` (1, 1)."""
    d_vec = np.asarray(Li) - np.asarray(Lj)
    d = float(np.linalg.norm(d_vec))
    u = d_vec / max(d, 1e-12)
    r = np.array([(d / s - rho) / sigma])
    J_i = (u / (s * sigma))[None, :]
    return r, J_i, -J_i, np.array([[-d / (s * s * sigma)]])


def ratio_factor(key_i: int, key_j: int, key_s: int, rho: float, sigma: float,
                 kernel: gtsam.noiseModel.Base | None = None) -> gtsam.CustomFactor:
    """``|L_i - L_j| / s ~ N(rho, sigma^2)`` as a unit-noise CustomFactor; ``kernel``: the
    unit noise model to use instead (e.g. a robust one, for heavy tails)."""

    def error(this: gtsam.CustomFactor, values: gtsam.Values, jacobians):
        r, J_i, J_j, J_s = ratio_error(
            values.atPoint3(key_i), values.atPoint3(key_j), values.atVector(key_s)[0], rho, sigma
        )
        if jacobians is not None:
            jacobians[0], jacobians[1], jacobians[2] = J_i, J_j, J_s
        return r

    return gtsam.CustomFactor(kernel or gtsam.noiseModel.Unit.Create(1), [key_i, key_j, key_s], error)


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


def relative_twist(Xa: gtsam.Pose3, Xb: gtsam.Pose3, D: gtsam.Pose3 | None) -> np.ndarray:
    """``Log(Xa^-1 Xb D^-1)`` (6,), rotation first: the body's motion seen from the camera
    between two frames, the camera's own motion ``D`` (cam2prevcam; None: unknown) taken out."""
    Y = Xa.between(Xb)
    return gtsam.Pose3.Logmap(Y if D is None else Y.compose(D.inverse()))


def _relative_twist(Xa: gtsam.Pose3, Xb: gtsam.Pose3, D: gtsam.Pose3 | None):
    """:func:`relative_twist` and its Jacobians wrt Xa and Xb."""
    Ha, Hb, Hlog = (np.zeros((6, 6), order="F") for _ in range(3))
    Y = Xa.between(Xb, Ha, Hb)
    if D is not None:
        Hy, Hd = np.zeros((6, 6), order="F"), np.zeros((6, 6), order="F")
        Y = Y.compose(D.inverse(), Hy, Hd)
        Ha, Hb = Hy @ Ha, Hy @ Hb
    a = gtsam.Pose3.Logmap(Y, Hlog)
    return a, Hlog @ Ha, Hlog @ Hb


def second_difference_error(X0: gtsam.Pose3, X1: gtsam.Pose3, X2: gtsam.Pose3, dt1: float, dt2: float,
                            D1: gtsam.Pose3 | None = None, D2: gtsam.Pose3 | None = None):  # fmt: skip
    """Residual (6,) ``Log(X1^-1 X2 D2^-1) / dt2 - Log(X0^-1 X1 D1^-1) / dt1`` (the change of
    the body's mean twist between two consecutive intervals, rotation first) and its Jacobians
    wrt X0, X1, X2. ``D1``, ``D2``: the camera's own motion over each interval (cam2prevcam;
    None: not known, the camera's motion is then part of the relative motion)."""
    return _second_difference(X0, X1, X2, dt1, dt2, D1, D2)[:4]


def _second_difference(X0, X1, X2, dt1, dt2, D1, D2):
    """:func:`second_difference_error` and the second interval's relative twist with its
    Jacobians wrt X1 and X2 (shared with the slow-motion rows)."""
    a, Ja0, Ja1 = _relative_twist(X0, X1, D1)
    b, Jb1, Jb2 = _relative_twist(X1, X2, D2)
    r = b / dt2 - a / dt1
    return r, -Ja0 / dt1, Jb1 / dt2 - Ja1 / dt1, Jb2 / dt2, b, Jb1, Jb2


def second_difference_factor(keys3: tuple[int, int, int], poses: tuple, dts: tuple[float, float], whiten: np.ndarray,
                             motions: tuple = (None, None), slow_whiten: np.ndarray | None = None
                             ) -> gtsam.LinearContainerFactor:  # fmt: skip
    """A constant-velocity prior on three consecutive poses without velocity variables: the
    change of mean twist, :func:`second_difference_error`, linearised at ``poses`` (their current
    estimates) and held as a GTSAM ``LinearContainerFactor``, so iSAM2 evaluates it in C++
    (a Python CustomFactor costs ~100x more, and more again for every value in the graph: the
    wrapper copies the Values into each call). Re-linearised by GTSAM to first order about that
    point; the relative motions it sees are a frame's, small, so the first order holds.
    ``whiten`` (6, 6): ``W.T @ W`` is the residual's information matrix
    (:func:`f2f_track.graph.noise.twist_change_whitener`). ``motions``: the camera's own motion
    over each interval, see :func:`second_difference_error`. ``slow_whiten`` (6, 6): also the
    second interval's own motion ``Log(X1^-1 X2 D2^-1)`` near zero, with that information
    (:func:`f2f_track.graph.noise.motion_whiteners`: the diver's motion is slow), in the same factor."""
    r, J0, J1_, J2_, m, J1, J2 = _second_difference(*poses, *dts, *motions)
    A = [whiten @ j for j in (J0, J1_, J2_)]
    b = -(whiten @ r)
    rows = 6
    if slow_whiten is not None:
        A = [
            np.vstack([A[0], np.zeros((6, 6))]),
            np.vstack([A[1], slow_whiten @ J1]),
            np.vstack([A[2], slow_whiten @ J2]),
        ]
        b = np.concatenate([b, -(slow_whiten @ m)])
        rows = 12
    lin = gtsam.JacobianFactor(keys3[0], A[0], keys3[1], A[1], keys3[2], A[2], b, gtsam.noiseModel.Unit.Create(rows))
    point = gtsam.Values()
    for k, X in zip(keys3, poses, strict=True):
        point.insert(k, X)
    return gtsam.LinearContainerFactor(lin, point)


def _unit_and_projector(v):
    norm = max(float(np.linalg.norm(v)), 1e-12)
    u = v / norm
    return u, (np.eye(3) - np.outer(u, u)) / norm


def symmetry_error(neck, ls, rs, lh, rh, sigma_rad: float, sigma_m: float):
    """Residual (5,) of a bilaterally symmetric torso and its Jacobians (5, 3) wrt each point.

    ``(u_s - u_h) / sigma_rad``: the shoulder line and the hip line parallel (left minus right,
    unit vectors; the depth slope of one follows the other's); ``(neck - m_s) . u_s / sigma_m``
    and ``(neck - m_h) . u_h / sigma_m``: the neck on the perpendicular bisector plane of the
    shoulders and of the hips (``m``: midpoints).
    """
    neck, ls, rs, lh, rh = (np.asarray(p, dtype=np.float64) for p in (neck, ls, rs, lh, rh))
    u_s, N_s = _unit_and_projector(ls - rs)
    u_h, N_h = _unit_and_projector(lh - rh)
    d_s, d_h = neck - 0.5 * (ls + rs), neck - 0.5 * (lh + rh)
    r = np.concatenate([(u_s - u_h) / sigma_rad, [d_s @ u_s / sigma_m, d_h @ u_h / sigma_m]])
    J = [np.zeros((5, 3)) for _ in range(5)]  # neck, ls, rs, lh, rh
    J[1][:3], J[2][:3] = N_s / sigma_rad, -N_s / sigma_rad
    J[3][:3], J[4][:3] = -N_h / sigma_rad, N_h / sigma_rad
    J[0][3], J[0][4] = u_s / sigma_m, u_h / sigma_m
    g_s, g_h = d_s @ N_s, d_h @ N_h
    J[1][3], J[2][3] = (-0.5 * u_s + g_s) / sigma_m, (-0.5 * u_s - g_s) / sigma_m
    J[3][4], J[4][4] = (-0.5 * u_h + g_h) / sigma_m, (-0.5 * u_h - g_h) / sigma_m
    return r, J


def symmetry_factor(torso_keys, sigma_rad: float, sigma_m: float, at=None) -> gtsam.NonlinearFactor:
    """:func:`symmetry_error` as a factor on the torso keys (neck, ls, rs, lh, rh).

    ``at`` (5, 3): linearise it there once and hold it as a ``LinearContainerFactor`` (as
    :func:`second_difference_factor`), which iSAM2 evaluates in C++: the Python factor is
    called at every relinearisation of its epoch (measured: +0.05 ms median and +0.7 ms p99
    per update). The shape moves millimetres within an epoch, so the first order holds."""
    torso_keys = list(torso_keys)
    if at is not None:
        point = gtsam.Values()
        for k, p in zip(torso_keys, np.asarray(at, dtype=np.float64), strict=True):
            point.insert(k, p)
        exact = symmetry_factor(torso_keys, sigma_rad, sigma_m)
        return gtsam.LinearContainerFactor(exact.linearize(point), point)

    def error(this: gtsam.CustomFactor, values: gtsam.Values, jacobians):
        r, J = symmetry_error(*(values.atPoint3(k) for k in torso_keys), sigma_rad, sigma_m)
        if jacobians is not None:
            for n in range(5):
                jacobians[n] = J[n]
        return r

    return gtsam.CustomFactor(gtsam.noiseModel.Unit.Create(5), torso_keys, error)
