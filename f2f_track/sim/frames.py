"""Stereo detections of a posed body, noise-free or with Gaussian pixel noise.

A first, small part of the simulator: projection through a rig and isotropic Gaussian detector
noise. Occlusion, outliers, label swaps and likelihood models are not modelled here.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from f2f_track.geometry.body import transform_points
from f2f_track.geometry.rig import StereoRig
from f2f_track.sim.poses import axis_rotation

__all__ = ["project_stereo", "add_pixel_noise", "SwaySequence", "sway_sequence"]


def project_stereo(rig: StereoRig, P_cam) -> tuple[np.ndarray, np.ndarray]:
    """Noise-free detections (6, 3) in both views of points (6, 3) in the left camera frame.

    Likelihoods are 1; points outside an image are NaN rows there.
    """
    P_cam = np.asarray(P_cam, dtype=np.float64)
    P_right = P_cam @ rig.R.T + rig.T
    views = []
    for cam, P in ((rig.left, P_cam), (rig.right, P_right)):
        det = np.column_stack([cam.project(P), np.ones(len(P))])
        det[~cam.in_image(det[:, :2]) | (P[:, 2] <= 0)] = np.nan
        views.append(det)
    return views[0], views[1]


def add_pixel_noise(det: np.ndarray, rng: np.random.Generator, sigma_px: float) -> np.ndarray:
    """A copy of ``det`` with N(0, sigma_px^2) added to u and v of each detected keypoint."""
    out = np.array(det, dtype=np.float64)
    out[:, :2] += rng.normal(0.0, sigma_px, size=(len(out), 2))
    return out


@dataclass(frozen=True)
class SwaySequence:
    """Ground truth of a diver swaying in front of the camera.

    ``t_s`` (N,), ``body2cam`` (N, 4, 4), ``shape_body`` (6, 3), ``P_cam`` (N, 6, 3).
    """

    t_s: np.ndarray
    body2cam: np.ndarray
    shape_body: np.ndarray
    P_cam: np.ndarray


def sway_sequence(shape_body, base_body2cam, duration_s: float, rate_hz: float,
                  sway_m: float = 0.15, yaw_rad: float = 0.35, period_s: float = 8.0) -> SwaySequence:  # fmt: skip
    """A diver at ``base_body2cam`` swaying sideways and yawing about the vertical camera axis."""
    t = np.arange(0.0, duration_s, 1.0 / rate_hz)
    phase = 2 * np.pi * t / period_s
    poses = np.repeat(np.asarray(base_body2cam, dtype=np.float64)[None], len(t), axis=0)
    for i, p in enumerate(phase):
        poses[i, :3, :3] = axis_rotation(1, yaw_rad * np.sin(p)) @ poses[i, :3, :3]
        poses[i, 0, 3] += sway_m * np.sin(0.5 * p)
        poses[i, 1, 3] += 0.3 * sway_m * np.sin(0.7 * p)
    P = np.stack([transform_points(T, shape_body) for T in poses])
    return SwaySequence(t, poses, np.asarray(shape_body, dtype=np.float64), P)
