"""``f2f-track servo``: the closed loop, a simulated robot driven by each method's IBVS twist."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from f2f_track.app.cli.common import (
    CAMERA_MOTIONS,
    add_force,
    add_rig,
    finite,
    poses,
    positive,
    resolve_rig,
    seed,
    usage_error,
)
from f2f_track.app.cli.tables import Column, Table, print_table
from f2f_track.app.progress import Progress
from f2f_track.detect import RENDER_MODEL
from f2f_track.io.outputs import atomic_text, check_output_folder

__all__ = ["add_parser", "run", "SERVO_COLUMNS", "servo_cells", "servo_table"]

#: The columns of a closed-loop run's summary (:class:`f2f_track.sim.servo.ServoSummary`).
SERVO_COLUMNS = (Column("method", "10"), Column("cam motion", "10"), Column("face 2nd half", "13.1%"),
                 Column("t face s", "8.1f"), Column("min m", "6.2f"), Column("out of view", "11d"),
                 Column("final m", "7.2f"), Column("final deg", "9.1f"), Column("twist err m/s", "13.3f"),
                 Column("rad/s", "6.3f"))  # fmt: skip


def servo_cells(method: str, camera_motion: str, s) -> tuple:
    """A summary's values under :data:`SERVO_COLUMNS`."""
    return (method, camera_motion, s.face_frac_second_half, s.time_to_face_s, s.min_distance_m, s.out_of_view_frames,
            s.final_pos_err_m, s.final_facing_err_deg, s.twist_err_lin_m_per_s, s.twist_err_ang_rad_per_s)


def add_parser(sub) -> None:
    from f2f_track.sim.servo import DIVER_MOTIONS, SERVO_METHODS

    sv = sub.add_parser("servo", help="close the loop: a simulated robot driven by each method's IBVS twist")
    add_rig(sv)
    add_force(sv)
    sv.add_argument("--pose", default="upright_facing", choices=poses(),
                    help="the diver's canonical pose (f2f_track.sim.poses)")  # fmt: skip
    sv.add_argument("--motion", default="hover", choices=tuple(DIVER_MOTIONS), help="the diver's own motion")
    sv.add_argument("--methods", nargs="+", dest="servo_methods", default=list(SERVO_METHODS),
                    choices=SERVO_METHODS, help="controller sources, side by side")  # fmt: skip
    sv.add_argument("--camera-motion", nargs="+", default=["none", "odometry"], choices=CAMERA_MOTIONS,
                    help="what the tracker is told of the camera's motion (one run each)")  # fmt: skip
    sv.add_argument("--sigma-px", type=positive, default=10.0, help="detector noise per axis, pixels at 640 px width")
    sv.add_argument("--distance-m", type=positive, default=3.5, help="start distance to the diver, metres")
    sv.add_argument("--bearing-deg", type=finite, default=35.0, help="start bearing off the diver's facing, degrees")
    sv.add_argument("--duration-s", type=positive, default=40.0, help="length of the run, seconds")
    sv.add_argument("--standoff-m", type=positive, default=2.0, help="desired standoff distance, metres")
    sv.add_argument("--seed", type=seed, default=1, help="random seed (diver, articulation, detector noise)")
    sv.add_argument("--out", type=Path, default=None, help="folder for servo.json and the figures")
    sv.add_argument("--images", action="store_true",
                    help="render both views every frame and detect with --model instead of the error model")
    sv.add_argument("--model", type=Path, default=RENDER_MODEL,
                    help="with --images: the keypoint model (default: the render-trained one)")  # fmt: skip
    sv.set_defaults(func=run)


def _spec(args, camera_motion: str):
    from f2f_track.sim.detector import DetectorModel
    from f2f_track.sim.servo import ServoSpec

    try:
        return ServoSpec(pose=args.pose, motion=args.motion, distance_m=args.distance_m,
                         bearing_rad=np.radians(args.bearing_deg), duration_s=args.duration_s,
                         standoff_m=args.standoff_m, detector=DetectorModel(sigma_px=args.sigma_px),
                         camera_motion=camera_motion)  # fmt: skip
    except ValueError as exc:
        usage_error(str(exc))


def servo_table(args, rig, summaries: dict, runs: dict) -> Table:
    source = f"rendered images through {args.model.name}" if args.images else f"detector {args.sigma_px} px at 640 px"
    table = Table(SERVO_COLUMNS, [
        f"servo: {args.pose}, diver {args.motion}, start {args.distance_m} m at {args.bearing_deg} deg, "
        f"{args.duration_s:g} s at 15 Hz; {source}; rig {rig.size[0]}x{rig.size[1]}; "
        f"seed {args.seed}; face to face: < 0.3 m and < 20 deg"])  # fmt: skip
    for name, s in summaries.items():
        table.add(*servo_cells(runs[name].method, runs[name].spec.camera_motion, s))
    return table


def run(args) -> None:
    from f2f_track.sim.servo import run_servo, summarize_servo

    if args.out is not None:
        from f2f_track.app.plots import require

        require()
        check_output_folder(args.out, ["servo.json", "trajectory.png", "servo_errors.png", "servo_status.png"],
                            [*(args.rig or ()), args.model], args.force)  # fmt: skip
    rig = resolve_rig(args.rig)
    model = None
    if args.images:
        from f2f_track.detect import load_detector

        model = load_detector(args.model)
    runs, bar = {}, Progress()
    shown = sys.stderr.isatty()
    for method in args.servo_methods:
        for cm in args.camera_motion if method == "tracker" else ("none",):
            name = method if method != "tracker" or len(args.camera_motion) == 1 else f"tracker ({cm})"
            runs[name] = run_servo(method, rig, _spec(args, cm), seed=args.seed,
                                   progress=lambda d, n, name=name: bar(name[:10], d, n) if shown else None,
                                   keypoint_model=model)  # fmt: skip
    bar.end()
    summaries = {name: summarize_servo(run) for name, run in runs.items()}
    print_table(servo_table(args, rig, summaries, runs))
    if args.out is not None:
        from f2f_track.app.plots import servo_figures

        args.out.mkdir(parents=True, exist_ok=True)
        atomic_text(args.out / "servo.json", json.dumps({n: vars(s) for n, s in summaries.items()}, indent=1))
        for path in servo_figures(runs, args.out):
            print(f"wrote {path}")
