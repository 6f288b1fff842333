"""Is the body turned the way the estimate says, or the mirror way? Evidence from the images.

A near-planar torso seen from a few metres through a short baseline projects almost the same
whether it is turned by +theta or by -theta from the line of sight (or tilted toward or away):
the two differ in which keypoints are nearer (stereo, weak at 10 px and 3 m) and in where the nose
bridge, in front of the chest, falls between the shoulders (one image, strong). A factor graph
started in the wrong one of the two can settle there: its shape adapts (the nose moves beside
the neck) and its covariance, local to that mode, looks confident. This module scores the two
against each frame's detections, independently of the graph, with a rigid template at the
estimated centroid (:func:`template_from_shape`: the estimate's own chest-plane geometry, which
both turns share, with anatomical depths and the nose bridge in front of the chest):

- the estimate's orientation ``R``, and its mirror ``R' = G F R``: ``F`` turns the body half a
  turn about the line of sight to its centroid, ``G`` half a turn about its new chest normal
  (which is the old one reflected about the line of sight). Points in the chest's plane keep
  their image and swap their depths about the centroid; the chest normal, and the nose bridge in
  front of it, swing to the other side of the line of sight. At a body facing the camera the two
  coincide;
- ``dL = sum over keypoints and views of [rho(e') - rho(e)] / (2 sigma^2)``: ``e`` the squared
  reprojection error in rectified pixels, ``rho`` capped at three sigmas (outliers, swaps), ``sigma``
  the detection's noise with the template's own error (``model_sigma_m`` at the keypoint's
  depth) added; with ``refit_iterations``, each hypothesis's pose is first fitted to the frame
  within its own turn (a generalised likelihood ratio: the estimate comes fitted to the data by
  the graph, its mirror does not, and unfitted the test backs whichever turn the graph holds).

``L``, accumulated with a forgetting time, is then a log-likelihood ratio of the estimate's turn
over its mirror: positive when the images back the estimate. Near facing the two turns part
little, and ``L`` is held to what the images can show there (:meth:`MirrorTest.add`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from f2f_track.geometry.se3 import so3_exp
from f2f_track.keypoints import NECK, NOSE_BRIDGE

__all__ = [
    "mirror_rotation",
    "mirror_evidence",
    "template_from_shape",
    "MirrorThresholds",
    "MirrorTest",
    "facing_deviation_rad",
]

_CAP_SIGMAS = 3.0


def mirror_rotation(R_body2cam, centroid_cam) -> np.ndarray:
    """The mirror orientation (3, 3) of a body at ``R_body2cam`` whose centroid is at
    ``centroid_cam`` (3,): ``G F R``, see the module."""
    v = np.asarray(centroid_cam, dtype=np.float64)
    v = v / np.linalg.norm(v)
    R = np.asarray(R_body2cam, dtype=np.float64)
    F = 2.0 * np.outer(v, v) - np.eye(3)
    n = F @ R[:, 2]
    G = 2.0 * np.outer(n, n) - np.eye(3)
    return G @ F @ R


def template_from_shape(shape_body, anatomy_body) -> np.ndarray:
    """The template (6, 3) for :func:`mirror_evidence`: the chest-plane geometry (body x, y) of
    ``shape_body`` (the estimate's own shape, body frame) with the depths (body z, relative to
    the neck) of ``anatomy_body`` (a template of the same size, e.g. the survey's mean shape
    scaled to the estimate's torso length), and the nose bridge on the midline.

    Both turns see the chest-plane geometry alike, and it varies with the body and with how its
    keypoints are defined (motion-capture hip joints 0.15-0.18 m apart against the survey's
    0.27 m, the neck joint 2-13 cm above the shoulders): taken from the survey it scored a body's
    own proportions as evidence and flipped correct tracks. The depths, and where the nose bridge
    sits across and in front of the chest, are what the graph in the wrong turn adapts to fit
    (the nose beside or behind the neck): taken from the estimate, a track started in the mirror
    was never found out (docs/experiments.md, "The mirror test"). So those come from anatomy.
    """
    shape_body = np.asarray(shape_body, dtype=np.float64)
    anatomy_body = np.asarray(anatomy_body, dtype=np.float64)
    template = shape_body.copy()
    # depths from anatomy, relative to the neck: the wrong turn's graph adapts them to fit
    template[:, 2] = shape_body[NECK, 2] + anatomy_body[:, 2] - anatomy_body[NECK, 2]
    # the nose bridge on the midline; its height the estimate's own (both turns see it)
    template[NOSE_BRIDGE, 0] = shape_body[NECK, 0] + anatomy_body[NOSE_BRIDGE, 0] - anatomy_body[NECK, 0]
    return template


def _errors(R, c, template_body, rect, obs):
    """Rectified image errors of the template at each hypothesis ``(R[h], c[h])`` (R (H, 3, 3),
    c (H, 3)): left (du, dv), right (du, dv), each (H, 6), the keypoints about the centroid
    (H, 6, 3) and the rectified points (H, 6, 3); None where a keypoint of any is at or behind
    the camera."""
    A = template_body @ R.transpose(0, 2, 1)
    Q = (c[:, None, :] + A) @ rect.R1.T
    z = Q[..., 2]
    if (z <= 0).any():
        return None
    f, cx, cy = rect.P1[0, 0], rect.P1[0, 2], rect.P1[1, 2]
    u, v = f * Q[..., 0] / z + cx, f * Q[..., 1] / z + cy
    obs_l, obs_r = obs
    return (u - obs_l[:, 0], v - obs_l[:, 1]), (u - f * rect.baseline_m / z - obs_r[:, 0], v - obs_r[:, 1]), A, Q


def _pinhole_jacobians(A, Q, rect):
    """d(u, v, u_right)/d(dtheta, dt), each (H, 6, 6), for left perturbations of each pose: a
    rotation about the centroid and a translation (camera frame)."""
    skew = np.zeros(A.shape + (3,))
    skew[..., 0, 1], skew[..., 0, 2], skew[..., 1, 2] = -A[..., 2], A[..., 1], -A[..., 0]
    skew[..., 1, 0], skew[..., 2, 0], skew[..., 2, 1] = A[..., 2], -A[..., 1], A[..., 0]
    eye = np.broadcast_to(np.eye(3), skew.shape)
    dQ = np.einsum("ij,hnjk->hnik", rect.R1, np.concatenate([-skew, eye], axis=-1))
    f, z = rect.P1[0, 0], Q[..., 2, None]
    du = f / z * (dQ[..., 0, :] - Q[..., 0, None] / z * dQ[..., 2, :])
    dv = f / z * (dQ[..., 1, :] - Q[..., 1, None] / z * dQ[..., 2, :])
    return du, dv, du + f * rect.baseline_m / z**2 * dQ[..., 2, :]


def _fit_costs(R, c, template_body, rect, obs, sigma2, cap, prior_w, iterations):
    """The capped cost of each turn hypothesis (R (H, 3, 3), c (H, 3)), its pose fitted to the
    frame first; all hypotheses in one batch.

    ``iterations`` Gauss-Newton steps on a rotation about the centroid and a translation, held to
    the start by a Gaussian prior of weights ``prior_w`` (6,), 1/sigma: each hypothesis is fitted
    within its own turn, not into the other. A keypoint and view whose error is at the cap does
    not pull (outliers, swaps). Returns (H,) ``sum over keypoints and views of min(e, cap) / (2
    sigma^2)`` plus the prior's cost; None where a keypoint of any hypothesis is at or behind the
    camera."""
    have = [np.isfinite(o[:, 0]) for o in obs]
    w = 1.0 / np.sqrt(sigma2)
    x = np.zeros((R.shape[0], 6))
    prior_info = np.diag(prior_w**2)
    for step in range(iterations + 1):
        errors = _errors(R, c, template_body, rect, obs)
        if errors is None:
            return None
        (du_l, dv_l), (du_r, dv_r), A, Q = errors
        e = [np.where(h, du**2 + dv**2, 0.0) for h, (du, dv) in zip(have, ((du_l, dv_l), (du_r, dv_r)), strict=True)]
        if step == iterations:
            data = ((np.minimum(e[0], cap) + np.minimum(e[1], cap)) / (2.0 * sigma2)).sum(axis=1)
            return data + 0.5 * ((prior_w * x) ** 2).sum(axis=1)
        use_l, use_r = ((h & (ek < cap)) * w for h, ek in zip(have, e, strict=True))
        Ju, Jv, Jur = _pinhole_jacobians(A, Q, rect)
        ul, ur = use_l[..., None], use_r[..., None]
        J = np.concatenate([Ju * ul, Jv * ul, Jur * ur, Jv * ur], axis=1)
        r = np.nan_to_num(np.concatenate([du_l * use_l, dv_l * use_l, du_r * use_r, dv_r * use_r], axis=1))
        Jt = J.transpose(0, 2, 1)
        dx = -np.linalg.solve(Jt @ J + prior_info, Jt @ r[..., None] + (prior_w**2 * x)[..., None])[..., 0]
        x = x + dx
        R, c = np.stack([so3_exp(dw) for dw in dx[:, :3]]) @ R, c + dx[:, 3:]
    raise AssertionError("unreachable: the last step returns")


def mirror_evidence(
    body2cam,
    template_body,
    rect,
    uv_rect_left,
    uv_rect_right,
    sigma_px,
    model_sigma_m,
    refit_iterations: int = 0,
    refit_sigma_rad: float = 0.15,
    refit_sigma_m: float = 0.1,
) -> float:
    """One frame's log-likelihood ratio of the estimated turn over its mirror.

    Parameters
    ----------
    body2cam : ndarray (4, 4)
        The estimate.
    template_body : ndarray (6, 3)
        A symmetric anatomical template in the body frame, metres, scaled to the estimate.
    rect : Rectification
        The rig's rectification (``StereoRig.rectification``): the comparison is in rectified
        pixels, where projection is a pinhole (no distortion to apply).
    uv_rect_left, uv_rect_right : ndarray (6, 2)
        The frame's detections in rectified pixels; NaN rows are not used.
    sigma_px : ndarray (6,)
        Each detection's noise, rectified pixels.
    model_sigma_m : ndarray (6,)
        How far each template keypoint may be from the diver's own, metres.
    refit_iterations : int
        Gauss-Newton steps fitting each hypothesis's pose to this frame before it is scored (a
        generalised likelihood ratio), each held to its start with ``refit_sigma_rad`` and
        ``refit_sigma_m``. 0: both scored where they are. The estimate is fitted to the data
        (through the graph, with its own shape) and its mirror is not: unfitted, the test
        favours whichever turn the graph holds, and a graph that slid into the mirror turn was
        backed by it (docs/model.md, "The mirror test").

    Returns
    -------
    float
        0 where either hypothesis puts a keypoint behind the camera.
    """
    c = np.asarray(body2cam[:3, 3], dtype=np.float64)
    R = np.asarray(body2cam[:3, :3], dtype=np.float64)
    obs = (np.asarray(uv_rect_left, dtype=np.float64), np.asarray(uv_rect_right, dtype=np.float64))
    z = (c + template_body @ R.T) @ rect.R1.T[:, 2]
    if (z <= 0).any():
        return 0.0
    sigma2 = sigma_px**2 + (model_sigma_m * rect.P1[0, 0] / z) ** 2
    cap = _CAP_SIGMAS**2 * sigma2
    prior_w = np.r_[np.full(3, 1.0 / refit_sigma_rad), np.full(3, 1.0 / refit_sigma_m)]
    costs = _fit_costs(np.stack([R, mirror_rotation(R, c)]), np.stack([c, c]), template_body, rect, obs, sigma2, cap,
                       prior_w, refit_iterations)  # fmt: skip
    if costs is None:
        return 0.0
    return float(costs[1] - costs[0])


def facing_deviation_rad(body2cam: np.ndarray) -> float:
    """Angle between the chest normal (body z) and the direction to the camera, radians."""
    R, t = body2cam[:3, :3], body2cam[:3, 3]
    to_camera = -t / max(float(np.linalg.norm(t)), 1e-12)
    return float(np.arccos(np.clip(R[:, 2] @ to_camera, -1.0, 1.0)))


@dataclass(frozen=True)
class MirrorThresholds:
    """The test's settings. ``tau_s``: forgetting time; the turn is ``ambiguous`` while the ratio
    is below ``ambiguous_below`` and the body is turned more than ``min_deviation_rad`` from
    facing the camera (near facing, the mirror is near facing too, and servoing on either is
    safe); ``mirrored`` below ``flip_below``: the data back the mirror pose. The ratio is held
    within ``+-bound`` (a bounded sequential test): however long the estimate was right, a turn
    into the mirror is seen after about ``bound - flip_below`` of contrary evidence, a second or
    two. The tracker's ``MirrorConfig`` is these plus how often to score, checked."""

    tau_s: float = 3.0
    ambiguous_below: float = 3.0
    flip_below: float = -6.0
    min_deviation_rad: float = math.radians(10.0)
    bound: float = 20.0
    full_bound_deviation_rad: float = math.radians(30.0)


@dataclass
class MirrorTest:
    """The accumulated evidence ``log_ratio`` of one track (a new track: a new test), under
    ``settings``."""

    settings: MirrorThresholds = field(default_factory=MirrorThresholds)
    log_ratio: float = 0.0
    last_t_s: float | None = None

    def add(self, t_s: float, evidence: float, deviation_rad: float | None = None) -> None:
        """Accumulate one frame's ``evidence`` for an estimate turned ``deviation_rad`` from
        facing the camera (None: far from facing). The two turns part by twice the deviation: near
        facing the images tell them apart little, and an estimate that passes there may come out
        on either side whatever it had shown before; so the ratio is held within ``bound * min(1,
        (deviation / full_bound_deviation_rad)^2)``, the order of what the images can show there."""
        s = self.settings
        if self.last_t_s is not None:
            self.log_ratio *= math.exp(-max(t_s - self.last_t_s, 0.0) / s.tau_s)
        bound = s.bound
        if deviation_rad is not None and s.full_bound_deviation_rad > 0:
            bound *= min(1.0, (deviation_rad / s.full_bound_deviation_rad) ** 2)
        self.log_ratio = min(max(self.log_ratio + evidence, -bound), bound)
        self.last_t_s = t_s

    def ambiguous(self, body2cam: np.ndarray) -> bool:
        s = self.settings
        return self.log_ratio < s.ambiguous_below and facing_deviation_rad(body2cam) > s.min_deviation_rad

    @property
    def mirrored(self) -> bool:
        return self.log_ratio < self.settings.flip_below
