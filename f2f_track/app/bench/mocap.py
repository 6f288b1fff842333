"""``f2f-track bench accuracy --bvh``: motion-capture takes as the diver, every method against
the instantaneous truth, the take's rigid floor, what the data alone allow, and the learned shape
against the take's."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from f2f_track.app.parallel import SERIAL, run_tasks
from f2f_track.geometry.rig import StereoRig
from f2f_track.keypoints import NECK, NOSE_BRIDGE
from f2f_track.sim.detector import DetectorModel

__all__ = ["TRACK_EVENTS", "MocapRow", "data_only_shape", "SHAPE_DIMENSIONS", "SCORED_DIMENSIONS", "take_dimensions",
           "mocap_row", "mocap_verdicts", "bench_mocap"]  # fmt: skip


TRACK_EVENTS = ("initializations", "lost", "mirror_flips", "mirror_flips_refused")


@dataclass(frozen=True)
class MocapRow:
    """One motion-capture take in one pose at one noise level: every method's summary (against
    the instantaneous true setpoint), the take's rigid floor (median over the frames after the
    first second) and the tracker's learned shape against the take's mean shape (relative errors
    of shoulder width, hip width and torso length, at the last estimate; and of the
    neck-to-nose-bridge distance against its mean over the frames: the head turns about the
    neck, so its mean shape's nose is nearer the neck than the nose ever is).

    ``data_bound_median_px``: what the data alone allow, the setpoint error of a prior-free shape
    estimated with the true body frame known in every frame (:func:`data_only_shape`), median
    after the first second; where it is far above the floor, no estimator reaches the floor
    without a prior deciding what the data do not show (a hidden side, a depth).

    ``shape_median_rel_err``: the same relative errors of the median over the tracker's
    estimates after the first second (one frame's shape follows the articulation; the median is
    the shape the track learned); ``data_shape_rel_err``: of the data-only shape, where the data
    alone get each dimension right.

    ``unavailable_s`` and ``events``: why the tracker's availability is what it is, the seconds
    after the first in each unavailable status and its counts of :data:`TRACK_EVENTS` (every
    initialisation, the first included; a flip re-initialises, so its frames are
    ``initializing``)."""

    take: str
    pose: str
    sigma_px: float
    summaries: tuple
    floor_median_px: float
    shape_rel_err: dict
    data_bound_median_px: float = float("nan")
    unavailable_s: dict = field(default_factory=dict)  # the tracker's, :func:`f2f_track.app.evaluation.unavailable_s`
    events: dict = field(default_factory=dict)  # the tracker's initialisations, losses and mirror flips (TRACK_EVENTS)
    shape_median_rel_err: dict = field(default_factory=dict)  # as shape_rel_err, each dimension's median after 1 s
    data_shape_rel_err: dict = field(default_factory=dict)  # as shape_rel_err, of the data-only shape


def data_only_shape(rig: StereoRig, left, right, body2cam) -> np.ndarray:
    """The shape (6, 3) the data alone give when the body frame is known: each frame's
    triangulated keypoints mapped into its true body frame (``body2cam`` (N, 4, 4)), the
    per-keypoint median over the frames; NaN for a keypoint no frame triangulates."""
    import warnings

    from f2f_track.geometry.body import invert_transform, transform_points
    from f2f_track.geometry.stereo import triangulate

    pts = [transform_points(invert_transform(T), triangulate(rig, left[j], right[j]).P_cam)
           for j, T in enumerate(body2cam)]  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # a keypoint never triangulated stays NaN
        return np.nanmedian(np.array(pts).reshape(-1, 6, 3), axis=0)


SHAPE_DIMENSIONS = ("shoulder_width", "hip_width", "torso_length", "neck_to_nose_bridge")


#: the dimensions scored (within 5 % at 2 px, 10 % at 10 px); the head's is reported beside them
SCORED_DIMENSIONS = SHAPE_DIMENSIONS[:3]


def _dimensions(S: np.ndarray) -> np.ndarray:
    """:data:`SHAPE_DIMENSIONS` (4,) of a shape (6, 3), metres."""
    from f2f_track.anthropometry import torso_length

    return np.array([np.linalg.norm(S[2] - S[3]), np.linalg.norm(S[4] - S[5]), torso_length(S),
                     np.linalg.norm(S[NOSE_BRIDGE] - S[NECK])])  # fmt: skip


def take_dimensions(shape_body) -> np.ndarray:
    """A take's :data:`SHAPE_DIMENSIONS` (4,), metres, from its body-frame keypoints (N, 6, 3):
    the widths and torso length of its mean shape, and the mean of each frame's
    neck-to-nose-bridge distance (a head turns about the neck: the mean shape's nose, an average
    of points on a sphere, lies nearer the neck than the nose ever does)."""
    S = np.asarray(shape_body, dtype=np.float64)
    out = _dimensions(S.mean(axis=0))
    out[3] = float(np.linalg.norm(S[:, NOSE_BRIDGE] - S[:, NECK], axis=1).mean())
    return out


def mocap_row(rig: StereoRig, path, pose: str, sigma: float, seed: int = 1, standoff_m: float = 2.0,
              duration_s: float = 30.0) -> MocapRow:  # fmt: skip
    """One cell of :func:`bench_mocap`: take ``path`` in ``pose`` at noise ``sigma``."""
    from f2f_track.app.evaluation import METHODS, rigid_floor_errors, run_method, summarize, unavailable_s
    from f2f_track.io.bvh import read_bvh
    from f2f_track.sim.mocap import mocap_scenario, take_keypoints

    take = take_keypoints(read_bvh(path))
    detector = DetectorModel(sigma_px=sigma)
    sc = mocap_scenario(take, rig, pose, detector, seed, duration_s)
    sigma_rig = detector.sigma_at(rig.size[0])
    runs = {m: run_method(m, sc, standoff_m, sigma_rig, keep_estimates=(m == "tracker")) for m in METHODS}
    after = sc.t_s >= 1.0
    truth_px = sc.true_setpoint_px(standoff_m)
    floor = rigid_floor_errors(sc.shape_body, truth_px, rig.left, standoff_m)
    last = next((e for e in reversed(runs["tracker"].estimates) if e is not None), None)
    truth = take_dimensions(sc.shape_body)
    rel = _dimensions(last.shape_body) / truth - 1.0 if last is not None else np.full(len(truth), np.nan)
    settled = [e.shape_body for e, a in zip(runs["tracker"].estimates, after, strict=True) if a and e is not None]
    rel_median = (np.median([_dimensions(S) for S in settled], axis=0) / truth - 1.0 if settled
                  else np.full(len(truth), np.nan))  # fmt: skip
    data_shape = data_only_shape(rig, sc.left[after], sc.right[after], sc.body2cam[after])
    rel_data = _dimensions(data_shape) / truth - 1.0  # NaN where a keypoint was never triangulated
    bound = float("inf")
    if np.isfinite(data_shape).all():  # the one shape against every frame, as the floor's mean shape is
        bound = float(np.median(rigid_floor_errors(data_shape[None], truth_px, rig.left, standoff_m)[after]))
    return MocapRow(Path(path).stem, pose, sigma, tuple(summarize(runs[m]) for m in METHODS),
                    float(np.median(floor[after])),
                    dict(zip(SHAPE_DIMENSIONS, rel.tolist(), strict=True)),
                    bound, unavailable_s(runs["tracker"]),
                    {k: int(runs["tracker"].counters.get(k, 0)) for k in TRACK_EVENTS},
                    dict(zip(SHAPE_DIMENSIONS, rel_median.tolist(), strict=True)),
                    dict(zip(SHAPE_DIMENSIONS, rel_data.tolist(), strict=True)))  # fmt: skip


def _scored(rows: list[MocapRow], field_name: str) -> np.ndarray:
    """The rows' relative errors ``field_name`` of :data:`SCORED_DIMENSIONS` (N, 3); NaN where missing."""
    return np.array([[getattr(r, field_name).get(k, np.nan) for k in SCORED_DIMENSIONS] for r in rows],
                    dtype=np.float64).reshape(len(rows), len(SCORED_DIMENSIONS))  # fmt: skip


def mocap_verdicts(rows: list[MocapRow]) -> list[dict]:
    """The counts per noise level of ``rows``: runs whose tracker is within the factor
    (1.5 at 2 px and below, else 2) of the rigid floor, whose data-only shape is, whose tracker
    is within it of max(floor, data); runs where the per-frame method's error is 10 or more times
    the tracker's (and the median of that ratio); runs whose learned :data:`SCORED_DIMENSIONS`
    are all within 5 % (2 px and below) or 10 % of the take's, at the last estimate and as the
    median over the run; runs whose data-only shape has them all within; runs whose median is
    within on every dimension the data-only shape gets within; runs with the tracker available
    99 % of the time or more. A NaN (no estimate, no shape) counts as not within."""
    out = []
    for sigma in sorted({r.sigma_px for r in rows}):
        mine = [r for r in rows if r.sigma_px == sigma]
        factor, tol = (1.5, 0.05) if sigma <= 2.0 else (2.0, 0.10)
        trk = np.array([r.summaries[0].err_median_px for r in mine])
        floor = np.array([r.floor_median_px for r in mine])
        data = np.array([r.data_bound_median_px for r in mine])
        per_frame = np.array([next((x.err_median_px for x in r.summaries if x.method == "per-frame"), np.nan)
                              for r in mine])  # fmt: skip
        shape, median, data_shape = (_scored(mine, name) for name in ("shape_rel_err", "shape_median_rel_err",
                                                                        "data_shape_rel_err"))  # fmt: skip
        shown = np.abs(data_shape) <= tol  # the dimensions the data alone get right
        out.append({
            "sigma_px": sigma, "runs": len(mine), "factor": factor, "shape_tol": tol,
            "within_floor": int(np.sum(trk <= factor * floor)),
            "data_within_floor": int(np.sum(data <= factor * floor)),
            "within_bound": int(np.sum(trk <= factor * np.fmax(floor, data))),
            "per_frame_10x": int(np.sum(per_frame >= 10.0 * trk)),
            "shape_within": int(np.sum(np.all(np.abs(shape) <= tol, axis=1))),
            "shape_median_within": int(np.sum(np.all(np.abs(median) <= tol, axis=1))),
            "data_shape_within": int(np.sum(np.all(shown, axis=1))),
            "shape_median_within_shown": int(np.sum(np.all((np.abs(median) <= tol) | ~shown, axis=1))),
            "available_99": int(sum(r.summaries[0].availability >= 0.99 for r in mine)),
            "median_trk_over_floor": float(np.median(trk / floor)),
            "median_per_frame_over_trk": float(np.median(per_frame / trk)),
        })  # fmt: skip
    return out


def bench_mocap(rig: StereoRig, takes, poses=("upright_facing", "upright_away", "inverted_facing", "side_on",
                                              "prone_facing"), sigmas_px=(2.0, 10.0), seed: int = 1,
                standoff_m: float = 2.0, duration_s: float = 30.0, scheduler: str | None = SERIAL,
                workers: int | None = None, progress=None) -> list[MocapRow]:  # fmt: skip
    """Every take (BVH paths) x pose x noise level through :func:`f2f_track.sim.mocap.mocap_scenario`,
    the cells on ``scheduler`` (:func:`f2f_track.app.parallel.run_tasks`), rows in this order."""
    cells = [(rig, path, pose, sigma, seed, standoff_m, duration_s) for path in takes for pose in poses
             for sigma in sigmas_px]  # fmt: skip
    names = [f"{Path(c[1]).stem} {c[2]} {c[3]:g} px" for c in cells]
    return run_tasks(mocap_row, cells, names, scheduler, workers, progress)
