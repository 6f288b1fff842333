"""The paper's Table I protocol on simulated frames: six poses x 1, 2, 3 m x 50 frames.

Kutzke, Wariar, Sattar (arXiv 2401.04320) report the summed setpoint error of the per-frame
method for a diver holding each of six poses at 1, 2 and 3 m. We hold each pose (with the usual
small sway, nod and twist, and the hovering robot's yaw) for 50 frames at 15 Hz through the
default detector model and score the per-frame method and the tracker on the same frames.

Which of our canonical poses stands for each of the paper's rows is in :data:`PAPER_POSES`: the
paper's prone rows are a horizontal, chest-down diver, head toward the camera ("at the surface",
seen from ahead) and feet toward it ("at the bottom").
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from f2f_track.app.evaluation import evaluate
from f2f_track.geometry.rig import StereoRig
from f2f_track.sim.detector import DetectorModel
from f2f_track.sim.scenarios import SCENARIOS, make_scenario

__all__ = ["PAPER_POSES", "DISTANCES_M", "Table1Cell", "run_table1"]

#: the paper's row -> our canonical pose
PAPER_POSES: dict[str, str] = {
    "prone (surface)": "prone_facing",
    "prone (bottom)": "prone_away",
    "upright facing": "upright_facing",
    "upright away": "upright_away",
    "inverted facing": "inverted_facing",
    "inverted away": "inverted_away",
}
DISTANCES_M = (1.0, 2.0, 3.0)


@dataclass(frozen=True)
class Table1Cell:
    """One pose at one distance: mean and std of the summed setpoint error (px) of each method
    over the frames where it gave an estimate, and how many of the frames that was."""

    pose: str
    distance_m: float
    frames: int
    per_frame_mean_px: float
    per_frame_std_px: float
    per_frame_frames: int
    tracker_mean_px: float
    tracker_std_px: float
    tracker_frames: int

    @property
    def ratio(self) -> float:
        """Per-frame mean / tracker mean."""
        return self.per_frame_mean_px / self.tracker_mean_px


def _stats(err: np.ndarray) -> tuple[float, float, int]:
    e = err[np.isfinite(err)]
    return (float(e.mean()), float(e.std()), int(e.size)) if e.size else (float("nan"), float("nan"), 0)


def run_table1(rig: StereoRig, sigma_px: float = 10.0, frames: int = 50, rate_hz: float = 15.0,
               standoff_m: float = 2.0, seed: int = 0) -> list[Table1Cell]:  # fmt: skip
    """Every row of :data:`PAPER_POSES` at every distance of :data:`DISTANCES_M`; each cell a new
    diver (body shape sampled from ANSUR II) and new detector noise, seeded from ``seed``."""
    base = dataclasses.replace(SCENARIOS["station_keeping"], yaw=lambda t: 0.0 * t, rate_hz=rate_hz,
                               duration_s=frames / rate_hz, frame_drop_rate=0.0, sway_m=0.05)  # fmt: skip
    cells = []
    for r, (row, pose) in enumerate(PAPER_POSES.items()):
        for c, distance in enumerate(DISTANCES_M):
            spec = dataclasses.replace(base, pose=pose, distance_m=distance)
            detector = DetectorModel(sigma_px=sigma_px)
            sc = make_scenario(spec, rig, detector, seed=seed + 10 * r + c)
            truth = sc.true_setpoint_px(standoff_m)
            res = [_stats(evaluate(m, rig, sc.t_s, sc.left, sc.right, truth, None, standoff_m,
                                   detector.sigma_at(rig.size[0])).setpoint_err_px)
                   for m in ("per-frame", "tracker")]  # fmt: skip
            cells.append(Table1Cell(row, distance, int(sc.t_s.size), *res[0], *res[1]))
    return cells
