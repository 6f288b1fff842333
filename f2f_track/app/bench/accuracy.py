"""``f2f-track bench accuracy``: every method on every simulated scenario against the ground
truth, and how close a causal estimate can get (the causal bound)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from f2f_track.app.parallel import SERIAL, run_tasks
from f2f_track.geometry.rig import StereoRig
from f2f_track.sim.detector import DetectorModel
from f2f_track.sim.scenarios import SCENARIOS, make_scenario

__all__ = ["AccuracyRow", "accuracy_row", "bench_accuracy", "CausalBoundRow", "bench_causal_bound"]


@dataclass(frozen=True)
class AccuracyRow:
    """One scenario at one noise level: every method's summary, and the tracker's batch median."""

    scenario: str
    sigma_px: float
    summaries: tuple  # Summary per method, in evaluation.METHODS order
    batch_median_px: float


def accuracy_row(rig: StereoRig, name: str, sigma: float, seed: int = 1, standoff_m: float = 2.0) -> AccuracyRow:
    """One cell of :func:`bench_accuracy`: scenario ``name`` at noise ``sigma``, every method."""
    from f2f_track.app.evaluation import METHODS, run_method, summarize

    detector = DetectorModel(sigma_px=sigma)
    sc = make_scenario(name, rig, detector, seed=seed)
    sigma_rig = detector.sigma_at(rig.size[0])
    runs = {m: run_method(m, sc, standoff_m, sigma_rig, batch=(m == "tracker")) for m in METHODS}
    b = runs["tracker"].batch.setpoint_err_px[sc.t_s >= 1.0]
    return AccuracyRow(name, sigma, tuple(summarize(runs[m]) for m in METHODS), float(np.median(b[np.isfinite(b)])))


def bench_accuracy(rig: StereoRig, sigmas_px=(2.0, 10.0), seed: int = 1, standoff_m: float = 2.0,
                   scheduler: str | None = SERIAL, workers: int | None = None,
                   progress=None) -> list[AccuracyRow]:  # fmt: skip
    """All scenarios of :data:`~f2f_track.sim.scenarios.SCENARIOS` with the default detector
    model (outliers, swaps, dropouts, occlusion) at each noise level; the tracker also in batch.
    The cells run on ``scheduler`` (:func:`f2f_track.app.parallel.run_tasks`); the rows are the
    same whichever it is, in this order."""
    cells = [(rig, name, sigma, seed, standoff_m) for sigma in sigmas_px for name in SCENARIOS]
    return run_tasks(accuracy_row, cells, [f"{c[1]} at {c[2]:g} px" for c in cells], scheduler, workers, progress)


@dataclass(frozen=True)
class CausalBoundRow:
    """One scenario at one noise level, at frames sampled once a second after the first: the
    causal tracker's median summed setpoint error, the bound (each sampled frame re-solved in
    batch from the frames up to it, :meth:`Tracker.smooth` ``until_t_s``), the whole log's batch."""

    scenario: str
    sigma_px: float
    frames: int
    causal_median_px: float
    bound_median_px: float
    batch_median_px: float


def bench_causal_bound(rig: StereoRig, sigmas_px=(2.0, 10.0), seed: int = 1, standoff_m: float = 2.0,
                       every_s: float = 1.0) -> list[CausalBoundRow]:  # fmt: skip
    """How far the causal tracker is from the best estimate its model allows without later
    frames, and how far that is from the whole log's batch solution (which sees the future)."""
    from f2f_track.baselines.methods import make_method
    from f2f_track.metrics import summed_setpoint_error_px

    rows = []
    for sigma in sigmas_px:
        for name in SCENARIOS:
            detector = DetectorModel(sigma_px=sigma)
            sc = make_scenario(name, rig, detector, seed=seed)
            tracker = make_method("tracker", rig, standoff_m, detector.sigma_at(rig.size[0]), keep_history=True)
            causal = [tracker.update(t, sc.left[j], sc.right[j]) for j, t in enumerate(sc.t_s)]
            batch = {e.t_s: e for e in tracker.smooth()}
            truth = sc.true_setpoint_px(standoff_m)
            samples = np.unique(np.searchsorted(sc.t_s, np.arange(1.0, sc.t_s[-1], every_s)))
            err = []
            for j in samples:
                t = float(sc.t_s[j])
                if causal[j] is None or t not in batch:
                    continue
                bound = tracker.smooth(until_t_s=t)[-1]
                err.append([summed_setpoint_error_px(e.setpoint_px, truth[j]) for e in (causal[j], bound, batch[t])])
            med = np.median(np.array(err), axis=0)
            rows.append(CausalBoundRow(name, sigma, len(err), *(float(m) for m in med)))
    return rows
