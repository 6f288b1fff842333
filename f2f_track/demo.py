"""The demo: the per-frame method on a generated sequence, against ground truth."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from f2f_track.anthropometry import mean_shape
from f2f_track.metrics import rotation_error_deg, summed_setpoint_error_px
from f2f_track.per_frame import per_frame_setpoint
from f2f_track.rig import StereoRig
from f2f_track.setpoint import setpoint
from f2f_track.sim.frames import add_pixel_noise, project_stereo, sway_sequence
from f2f_track.sim.poses import canonical_body2cam

__all__ = ["DemoRow", "run_per_frame_demo", "DEFAULT_RIG"]

DEFAULT_RIG = Path(__file__).resolve().parent.parent / "calib" / "paper_640x480.yaml"


@dataclass(frozen=True)
class DemoRow:
    """Summary of one noise level: the paper's metric over frames with an estimate."""

    sigma_px: float
    frames: int
    available: int
    err_mean_px: float
    err_std_px: float
    err_median_px: float
    rot_median_deg: float


def run_per_frame_demo(rig: StereoRig, sigmas_px=(0.0, 2.0, 10.0), duration_s: float = 20.0,
                       rate_hz: float = 15.0, distance_m: float = 2.5, standoff_m: float = 2.0,
                       seed: int = 0) -> list[DemoRow]:  # fmt: skip
    """Run :func:`per_frame_setpoint` on a swaying diver at each noise level."""
    shape = mean_shape()
    seq = sway_sequence(shape, canonical_body2cam("upright_facing", distance_m), duration_s, rate_hz)
    truth = setpoint(shape, rig.left, standoff_m).px
    rng = np.random.default_rng(seed)
    rows = []
    for sigma in sigmas_px:
        errs, rots = [], []
        for t, T, P in zip(seq.t_s, seq.body2cam, seq.P_cam, strict=True):
            left, right = project_stereo(rig, P)
            est = per_frame_setpoint(rig, add_pixel_noise(left, rng, sigma), add_pixel_noise(right, rng, sigma),
                                     standoff_m, t_s=t)  # fmt: skip
            if est is not None:
                errs.append(summed_setpoint_error_px(est.setpoint_px, truth))
                rots.append(rotation_error_deg(est.body2cam[:3, :3], T[:3, :3]))
        e = np.array(errs) if errs else np.full(1, np.nan)
        rows.append(DemoRow(sigma, len(seq.t_s), len(errs), float(e.mean()), float(e.std()), float(np.median(e)),
                            float(np.median(rots)) if rots else float("nan")))  # fmt: skip
    return rows
