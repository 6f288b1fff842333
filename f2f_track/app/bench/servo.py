"""``f2f-track bench servo``: the closed-loop grid (rigs x poses x diver motions x noise, every
method) and its verdicts against perfect perception."""

from __future__ import annotations

from dataclasses import dataclass

from f2f_track.app.parallel import SERIAL, run_tasks
from f2f_track.geometry.rig import StereoRig
from f2f_track.sim.detector import DetectorModel

__all__ = ["ServoRow", "servo_row", "bench_servo", "servo_verdicts"]


@dataclass(frozen=True)
class ServoRow:
    """One closed-loop run of ``f2f-track bench servo``: where, what, and its summary."""

    rig: str
    pose: str
    motion: str
    sigma_px: float
    camera_motion: str
    summary: object  # f2f_track.sim.servo.ServoSummary


def servo_row(rig_name: str, rig: StereoRig, pose: str, motion: str, sigma: float, method: str, camera_motion: str,
              seed: int = 1, duration_s: float = 40.0) -> ServoRow:  # fmt: skip
    """One run of :func:`bench_servo`."""
    from f2f_track.sim.servo import ServoSpec, run_servo, summarize_servo

    spec = ServoSpec(pose=pose, motion=motion, duration_s=duration_s, detector=DetectorModel(sigma_px=sigma),
                     camera_motion=camera_motion)  # fmt: skip
    run = run_servo(method, rig, spec, seed=seed)
    return ServoRow(rig_name, pose, motion, sigma, camera_motion, summarize_servo(run))


def bench_servo(rigs: dict, poses, sigmas_px, motions=("hover",), methods=("perfect", "tracker", "kalman", "per-frame"),
                camera_motions=("none", "odometry"), seed: int = 1, duration_s: float = 40.0,
                progress=None, scheduler: str | None = SERIAL,
                workers: int | None = None) -> list[ServoRow]:  # fmt: skip
    """The closed-loop grid: every rig (name -> StereoRig) x pose x diver motion x noise, each
    method; the tracker once per ``camera_motions`` entry (the others never use it). The runs go
    to ``scheduler`` (:func:`f2f_track.app.parallel.run_tasks`); the rows are the same whichever
    it is, in this order."""
    runs = [(rig_name, rig, pose, motion, sigma, method, cm, seed, duration_s)
            for rig_name, rig in rigs.items() for pose in poses for motion in motions for sigma in sigmas_px
            for method in methods for cm in (camera_motions if method == "tracker" else ("none",))]  # fmt: skip
    names = [f"{r[0]} {r[2]} {r[3]} {r[4]:g} px {r[5]} ({r[6]})" for r in runs]
    return run_tasks(servo_row, runs, names, scheduler, workers, progress)


def servo_verdicts(rows: list[ServoRow], methods) -> list[dict]:
    """Per ``(method, camera_motion)`` of ``methods``, against the perfect-perception row of the
    same rig, pose, motion and noise: runs converged where the reference converged, runs whose
    face-to-face fraction is within 10 % of the reference's, runs with more frames out of view
    than the reference plus 2 % of the frames, and the closest approach (m)."""
    perfect = {(r.rig, r.pose, r.motion, r.sigma_px): r.summary for r in rows if r.summary.method == "perfect"}
    out = []
    for method, cm in methods:
        mine = [r for r in rows if r.summary.method == method and r.camera_motion == cm]
        if not mine:
            continue
        ref = [perfect[(r.rig, r.pose, r.motion, r.sigma_px)] for r in mine]
        out.append({
            "method": method, "camera_motion": cm, "runs": len(mine),
            "reference_converged": sum(p.converged for p in ref),
            "converged": sum(r.summary.converged and p.converged for r, p in zip(mine, ref, strict=True)),
            "within_10pct": sum(p.face_frac_second_half - r.summary.face_frac_second_half
                                <= 0.1 * p.face_frac_second_half for r, p in zip(mine, ref, strict=True)),
            "more_out_of_view": sum(r.summary.out_of_view_frames > p.out_of_view_frames + 0.02 * r.summary.frames
                                    for r, p in zip(mine, ref, strict=True)),
            "min_distance_m": min(r.summary.min_distance_m for r in mine),
        })  # fmt: skip
    return out
