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
  depth) added.

``L``, accumulated with a forgetting time, is then a log-likelihood ratio of the estimate's turn
over its mirror: positive when the images back the estimate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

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
    was never found out (docs/tracker.md). So those come from anatomy.
    """
    shape_body = np.asarray(shape_body, dtype=np.float64)
    anatomy_body = np.asarray(anatomy_body, dtype=np.float64)
    template = shape_body.copy()
    # depths from anatomy, relative to the neck: the wrong turn's graph adapts them to fit
    template[:, 2] = shape_body[NECK, 2] + anatomy_body[:, 2] - anatomy_body[NECK, 2]
    # the nose bridge on the midline; its height the estimate's own (both turns see it)
    template[NOSE_BRIDGE, 0] = shape_body[NECK, 0] + anatomy_body[NOSE_BRIDGE, 0] - anatomy_body[NECK, 0]
    return template


def mirror_evidence(body2cam, template_body, rect, uv_rect_left, uv_rect_right, sigma_px, model_sigma_m) -> float:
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

    Returns
    -------
    float
        0 where either hypothesis puts a keypoint behind the camera.
    """
    c = body2cam[:3, 3]
    R = body2cam[:3, :3]
    P = np.concatenate([c + template_body @ R.T, c + template_body @ mirror_rotation(R, c).T]) @ rect.R1.T  # (12, 3)
    z = P[:, 2]
    if (z <= 0).any():
        return 0.0
    f, cx, cy = rect.P1[0, 0], rect.P1[0, 2], rect.P1[1, 2]
    u, v = f * P[:, 0] / z + cx, f * P[:, 1] / z + cy
    u_right = u - f * rect.baseline_m / z
    sigma2 = np.tile(sigma_px**2, 2) + (np.tile(model_sigma_m, 2) * f / z) ** 2
    cap = _CAP_SIGMAS**2 * sigma2
    obs_l, obs_r = np.tile(uv_rect_left, (2, 1)), np.tile(uv_rect_right, (2, 1))
    e = np.minimum((u - obs_l[:, 0]) ** 2 + (v - obs_l[:, 1]) ** 2, cap)
    e = np.nan_to_num(e, nan=0.0) + np.nan_to_num(np.minimum((u_right - obs_r[:, 0]) ** 2 + (v - obs_r[:, 1]) ** 2,
                                                             cap), nan=0.0)  # fmt: skip
    e = e / (2.0 * sigma2)
    return float(e[6:].sum() - e[:6].sum())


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


@dataclass
class MirrorTest:
    """The accumulated evidence ``log_ratio`` of one track (a new track: a new test), under
    ``settings``."""

    settings: MirrorThresholds = field(default_factory=MirrorThresholds)
    log_ratio: float = 0.0
    last_t_s: float | None = None

    def add(self, t_s: float, evidence: float) -> None:
        s = self.settings
        if self.last_t_s is not None:
            self.log_ratio *= math.exp(-max(t_s - self.last_t_s, 0.0) / s.tau_s)
        self.log_ratio = min(max(self.log_ratio + evidence, -s.bound), s.bound)
        self.last_t_s = t_s

    def ambiguous(self, body2cam: np.ndarray) -> bool:
        s = self.settings
        return self.log_ratio < s.ambiguous_below and facing_deviation_rad(body2cam) > s.min_deviation_rad

    @property
    def mirrored(self) -> bool:
        return self.log_ratio < self.settings.flip_below
