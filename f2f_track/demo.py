"""The demo: the methods side by side on generated scenarios with ground truth."""

from __future__ import annotations

import dataclasses
from pathlib import Path

from f2f_track.evaluation import METHODS, Summary, run_method, summarize
from f2f_track.rig import StereoRig
from f2f_track.sim.detector import DetectorModel
from f2f_track.sim.scenarios import SCENARIOS, make_scenario

__all__ = ["DEFAULT_RIG", "DemoResult", "run_demo"]

DEFAULT_RIG = Path(__file__).resolve().parent.parent / "calib" / "paper_640x480.yaml"


@dataclasses.dataclass(frozen=True)
class DemoResult:
    scenario: str
    sigma_px: float
    summaries: tuple[Summary, ...]  # in METHODS order


def run_demo(rig: StereoRig, scenarios=("station_keeping", "side_on"), sigmas_px=(2.0, 10.0),
             duration_s: float = 20.0, standoff_m: float = 2.0, seed: int = 0) -> list[DemoResult]:  # fmt: skip
    """Each scenario at each detector noise (with the default outliers, swaps and dropouts),
    every method of :data:`~f2f_track.evaluation.METHODS`, scored against the ground truth."""
    out = []
    for name in scenarios:
        spec = dataclasses.replace(SCENARIOS[name], duration_s=duration_s)
        for sigma in sigmas_px:
            sc = make_scenario(spec, rig, DetectorModel(sigma_px=sigma), seed=seed)
            runs = tuple(summarize(run_method(m, sc, standoff_m, sigma)) for m in METHODS)
            out.append(DemoResult(name, sigma, runs))
    return out
