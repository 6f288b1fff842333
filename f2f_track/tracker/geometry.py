"""The rig as the factor graph sees it, the pixel noise models, and two small SE(3) helpers."""

from __future__ import annotations

import gtsam
import numpy as np

from f2f_track.geometry.rig import StereoRig
from f2f_track.geometry.se3 import pose_adjoint
from f2f_track.graph import noise
from f2f_track.tracker.config import NoiseConfig

__all__ = ["RectifiedGeometry", "PixelNoise", "pose_adjoint", "values_of"]


class RectifiedGeometry:
    """The rig's rectified stereo camera for GTSAM, computed once.

    ``K_stereo``, ``K_mono``: calibrations of the rectified pair; ``rectL_in_camL`` and
    ``rectR_in_camL``: the rectified views' poses in the left optical frame (the factors'
    ``body_P_sensor``); ``px_scale``: raw pixel noise to rectified pixel noise, to first order;
    ``f_raw_px``: the left camera's focal length (angles to pixels for the gates).
    """

    def __init__(self, rig: StereoRig):
        rect = rig.rectification
        f, cx, cy = rect.f_px, rect.P1[0, 2], rect.P1[1, 2]
        self.K_stereo = gtsam.Cal3_S2Stereo(f, f, 0.0, cx, cy, rect.baseline_m)
        self.K_mono = gtsam.Cal3_S2(f, f, 0.0, cx, cy)
        self.rectL_in_camL = gtsam.Pose3(gtsam.Rot3(rect.R1.T), np.zeros(3))
        R_rectR = rect.R2 @ rig.R  # camL -> rectified right
        self.rectR_in_camL = gtsam.Pose3(gtsam.Rot3(R_rectR.T), -rig.R.T @ rig.T)
        self.px_scale = f / float(np.mean([rig.left.K[0, 0], rig.right.K[0, 0]]))
        self.f_raw_px = float(rig.left.K[0, 0])
        self.f_rect_px = float(f)


class PixelNoise:
    """Robust pixel noise models per likelihood, kept per likelihood rounded to 0.001 (sigma
    within 0.1 %): three wrapper calls fewer per factor. Sigma in rectified pixels:
    ``sigma_px * px_scale / max(likelihood, pcutoff)**likelihood_power``."""

    def __init__(self, cfg: NoiseConfig, px_scale: float):
        self.cfg, self.px_scale = cfg, px_scale
        self._models: dict[tuple[str, float], gtsam.noiseModel.Base] = {}

    def sigma_rect(self, likelihood: float) -> float:
        cfg = self.cfg
        return cfg.sigma_px * self.px_scale / max(likelihood, cfg.pcutoff) ** cfg.likelihood_power

    def model(self, kind: str, likelihood: float) -> gtsam.noiseModel.Base:
        """The ``"stereo"`` (uL, uR, v) or ``"mono"`` (u, v) model."""
        key = (kind, round(likelihood, 3))
        model = self._models.get(key)
        if model is None:
            sigma = self.sigma_rect(key[1])
            base = noise.stereo_px(sigma) if kind == "stereo" else noise.mono_px(sigma)
            model = self._models[key] = noise.robust(base, self.cfg.robust_kernel, self.cfg.robust_k)
        return model


def values_of(graph: gtsam.NonlinearFactorGraph, values: gtsam.Values) -> gtsam.Values:
    """The entries of ``values`` that ``graph`` involves (typed by the key's letter)."""
    out = gtsam.Values()
    for key in graph.keyVector():
        kind = chr(gtsam.Symbol(key).chr())
        if kind == "x":
            out.insert(key, values.atPose3(key))
        elif kind == "s":
            out.insert(key, values.atVector(key))
        else:
            out.insert(key, values.atPoint3(key))
    return out
