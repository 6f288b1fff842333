"""A detector error model like a DeepLabCut network's, applied to true projections.

Per keypoint and view: Gaussian pixel error (``sigma_px`` at 640 px image width, scaled with
the width), a likelihood that falls with the error, heavy-tailed outliers, dropouts (likelihood
below the cut-off), left/right label swaps of the shoulders or hips, and occlusion. An occluded
keypoint is not simply missing: like a pose network, the detector still answers, far off and
with a low likelihood that sometimes passes the cut-off. Self-occlusion follows the body's
orientation: side-on, the far shoulder and hip are hidden; facing away, the nose bridge is.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from f2f_track.keypoints import LEFT_HIP, LEFT_SHOULDER, N_KEYPOINTS, NOSE_BRIDGE, RIGHT_HIP, RIGHT_SHOULDER

__all__ = ["DetectorModel", "self_occlusion", "REFERENCE_WIDTH_PX"]

#: Image width at which ``sigma_px`` and the outlier scale are given.
REFERENCE_WIDTH_PX = 640
_LEFT_SIDE = (LEFT_SHOULDER, LEFT_HIP)
_RIGHT_SIDE = (RIGHT_SHOULDER, RIGHT_HIP)
_PAIRS = ((LEFT_SHOULDER, RIGHT_SHOULDER), (LEFT_HIP, RIGHT_HIP))


@dataclass(frozen=True)
class DetectorModel:
    """Error model of a keypoint detector; pixel figures at 640 px image width.

    Attributes
    ----------
    sigma_px : float
        Per-axis Gaussian error of a visible keypoint (the paper reports a 12.75 px test error).
    outlier_rate : float
        Probability that a detection is an outlier: Cauchy-distributed error of scale
        ``outlier_scale_px``, likelihood as for a good detection.
    outlier_scale_px : float
    swap_rate : float
        Probability per view and frame that the shoulders or the hips (one pair, at random) come
        with their left/right labels swapped.
    dropout_rate : float
        Probability that a visible keypoint is missed (likelihood below the cut-off).
    occluded_sigma_px : float
        Error of the guess for an occluded keypoint.
    occluded_max_likelihood : float
        Its likelihood is uniform on [0, this].
    side_on_cos : float
        Side-on when the body's left-right axis is within acos(sqrt(1 - side_on_cos^2)) of the
        direction to the camera (for an upright diver: |cos| of the angle between the chest
        normal and that direction below this): the far shoulder and hip are occluded.
    away_cos : float
        Facing away when that cosine is below ``-away_cos``: the nose bridge is occluded.
    """

    sigma_px: float = 10.0
    outlier_rate: float = 0.04
    outlier_scale_px: float = 60.0
    swap_rate: float = 0.02
    dropout_rate: float = 0.03
    occluded_sigma_px: float = 40.0
    occluded_max_likelihood: float = 0.15
    side_on_cos: float = 0.35
    away_cos: float = 0.3

    def sigma_at(self, width_px: int) -> float:
        """``sigma_px`` in pixels of an image ``width_px`` wide: what an estimator should be told."""
        return self.sigma_px * width_px / REFERENCE_WIDTH_PX

    def detect(self, uv_px: np.ndarray, visible: np.ndarray, rng: np.random.Generator, width_px: int) -> np.ndarray:
        """Detections (6, 3) of one view from true pixels (6, 2) and visibility (6,).

        NaN rows in ``uv_px`` (outside the image or behind the camera) stay NaN.
        """
        scale = width_px / REFERENCE_WIDTH_PX
        sigma = self.sigma_at(width_px)
        err = rng.normal(0.0, sigma, (N_KEYPOINTS, 2))
        outlier = rng.random(N_KEYPOINTS) < self.outlier_rate
        err[outlier] = self.outlier_scale_px * scale * rng.standard_cauchy((int(outlier.sum()), 2))
        r = np.linalg.norm(err, axis=1) / max(sigma, 1e-9)
        lik = np.clip(rng.uniform(0.75, 1.0, N_KEYPOINTS) * np.exp(-0.5 * (np.minimum(r, 6.0) / 3.0) ** 2), 0, 1)
        lik[outlier] = rng.uniform(0.3, 1.0, int(outlier.sum()))
        hidden = ~np.asarray(visible, dtype=bool)
        err[hidden] = rng.normal(0.0, self.occluded_sigma_px * scale, (int(hidden.sum()), 2))
        lik[hidden] = rng.uniform(0.0, self.occluded_max_likelihood, int(hidden.sum()))
        drop = rng.random(N_KEYPOINTS) < self.dropout_rate
        lik[drop] = rng.uniform(0.0, 0.04, int(drop.sum()))
        det = np.column_stack([np.asarray(uv_px, dtype=np.float64) + err, lik])
        if rng.random() < self.swap_rate:
            a, b = _PAIRS[rng.integers(2)]
            det[[a, b]] = det[[b, a]]
        det[np.isnan(uv_px).any(axis=1)] = np.nan
        return det


def self_occlusion(body2cam: np.ndarray, model: DetectorModel) -> np.ndarray:
    """Visibility (6,) of the keypoints of a body at ``body2cam`` (the camera at the origin)."""
    R, t = body2cam[:3, :3], body2cam[:3, 3]
    to_camera = -t / np.linalg.norm(t)
    facing = R[:, 2] @ to_camera  # cos between the chest normal and the direction to the camera
    right_toward = R[:, 0] @ to_camera  # body x points to the diver's right
    visible = np.ones(N_KEYPOINTS, dtype=bool)
    if abs(right_toward) > np.sqrt(1.0 - model.side_on_cos**2):
        visible[list(_LEFT_SIDE if right_toward > 0 else _RIGHT_SIDE)] = False
    if facing < -model.away_cos:
        visible[NOSE_BRIDGE] = False
    return visible
