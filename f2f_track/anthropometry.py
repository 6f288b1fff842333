"""Torso proportions from the ANSUR II survey, and body shapes built from them.

The statistics in ``data/anthropometry.json`` are derived by ``scripts/derive_anthropometry.py``
from the ANSUR II public data (Gordon et al. 2014, NATICK/TR-15/007). Segment lengths, metres:
shoulder width (biacromial), hip width (bicristal), torso length (neck base to hip level), head
height (neck base to eye level) and shoulder rise (acromion above the neck base).

ANSUR measures no front-to-back offsets between these landmarks; :func:`shape_from_segments`
uses the fixed offsets below (assumptions, not survey data).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import cache
from importlib import resources

import numpy as np

from f2f_track.geometry.body import body_frame, invert_transform, transform_points

__all__ = [
    "SEGMENTS",
    "SegmentStats",
    "segment_stats",
    "shape_from_segments",
    "mean_shape",
    "body_segments",
    "citation",
    "RatioPrior",
    "ratio_priors",
    "torso_length",
]

SEGMENTS = ("shoulder_width_m", "hip_width_m", "torso_length_m", "head_height_m", "shoulder_rise_m")
#: Assumed offsets along the chest normal relative to the neck base (+ = forward), metres.
NOSE_FORWARD_M = 0.06
SHOULDER_BACK_M = 0.05
HIP_BACK_M = 0.04


@dataclass(frozen=True)
class SegmentStats:
    """Mean (5,) and covariance (5, 5) of :data:`SEGMENTS` for one group, metres."""

    group: str
    n: int
    mean: np.ndarray
    cov: np.ndarray
    ratio_mean: np.ndarray
    ratio_std: np.ndarray

    def sample(self, rng: np.random.Generator, n: int | None = None) -> np.ndarray:
        """Draw segment vectors from a Gaussian with the survey's mean and covariance."""
        return rng.multivariate_normal(self.mean, self.cov, size=n)


@cache
def _doc() -> dict:
    return json.loads(resources.files("f2f_track").joinpath("data/anthropometry.json").read_text())


def citation() -> str:
    return _doc()["source"]


@cache
def segment_stats(group: str = "pooled") -> SegmentStats:
    """Statistics of ``"female"``, ``"male"`` or ``"pooled"``."""
    doc = _doc()
    if group not in ("female", "male", "pooled"):
        raise ValueError(f"group must be 'female', 'male' or 'pooled', got {group!r}")
    g = doc[group]
    return SegmentStats(
        group, g["n"], np.array(g["segments"]["mean"]), np.array(g["segments"]["cov"]),
        np.array(g["ratios_to_torso_length"]["mean"]), np.array(g["ratios_to_torso_length"]["std"]),
    )  # fmt: skip


def shape_from_segments(segments) -> np.ndarray:
    """The six keypoints (6, 3) in their own body frame, metres, from a segment vector (5,).

    The result's body frame (:func:`f2f_track.geometry.body.body_frame`) is the identity.
    """
    sw, hw, torso, head, rise = np.asarray(segments, dtype=np.float64)
    # anatomical frame: x to the diver's right, y down, z out of the chest; origin at the neck base
    P = np.array([
        [0.0, -head, NOSE_FORWARD_M],
        [0.0, 0.0, 0.0],
        [-sw / 2, -rise, -SHOULDER_BACK_M],
        [sw / 2, -rise, -SHOULDER_BACK_M],
        [-hw / 2, torso, -HIP_BACK_M],
        [hw / 2, torso, -HIP_BACK_M],
    ])  # fmt: skip
    return transform_points(invert_transform(body_frame(P)), P)


def body_segments(torso_length_m: float, group: str = "pooled", rng: np.random.Generator | None = None
                  ) -> dict[str, float]:  # fmt: skip
    """Limb lengths, head size and girths (metres, ``body_segments`` of the JSON) of a body with
    the given torso length: the survey's Gaussian conditioned on it, its mean or, with ``rng``, a
    draw. For drawing divers (:mod:`f2f_track.sim.render`); the tracker does not use these."""
    if group not in ("female", "male", "pooled"):
        raise ValueError(f"group must be 'female', 'male' or 'pooled', got {group!r}")
    doc = _doc()
    names, g = doc["body_segments"], doc["body"][group]
    mean, cov = np.array(g["mean"]), np.array(g["cov"])
    gain = cov[1:, 0] / cov[0, 0]  # torso length is the first segment
    cond_mean = mean[1:] + gain * (torso_length_m - mean[0])
    cond_cov = cov[1:, 1:] - np.outer(gain, cov[0, 1:])
    values = cond_mean if rng is None else rng.multivariate_normal(cond_mean, cond_cov)
    return dict(zip(names[1:], np.maximum(values, 0.01).tolist(), strict=True))


def mean_shape(group: str = "pooled") -> np.ndarray:
    """:func:`shape_from_segments` of the group's mean segments."""
    return shape_from_segments(segment_stats(group).mean)


@dataclass(frozen=True)
class RatioPrior:
    """``|P[i] - P[j]| / torso ~ N(mean, std^2)``, torso = distance from the neck to the hip midpoint."""

    name: str
    i: int
    j: int
    mean: float
    std: float


def torso_length(P) -> float:
    """Distance from the neck to the hip midpoint of keypoints ``P`` (6, 3), metres."""
    P = np.asarray(P, dtype=np.float64)
    return float(np.linalg.norm(P[1] - 0.5 * (P[4] + P[5])))


@cache
def ratio_priors(group: str = "pooled") -> tuple[RatioPrior, ...]:
    """Shoulder width, hip width and neck-to-nose-bridge distance relative to the torso length.

    Means are those of the group's mean shape (3-D distances, including the assumed
    front-to-back offsets); spreads are the survey's standard deviations of the ratios.
    """
    stats = segment_stats(group)
    P = shape_from_segments(stats.mean)
    torso = torso_length(P)
    sw_std, hw_std, head_std = stats.ratio_std
    return (
        RatioPrior("shoulder_width", 2, 3, float(np.linalg.norm(P[2] - P[3]) / torso), float(sw_std)),
        RatioPrior("hip_width", 4, 5, float(np.linalg.norm(P[4] - P[5]) / torso), float(hw_std)),
        RatioPrior("neck_to_nose_bridge", 0, 1, float(np.linalg.norm(P[0] - P[1]) / torso), float(head_std)),
    )
