"""``f2f-track bench servo``: the closed-loop grid (rigs x poses x diver motions x noise), every
method, and the verdicts against perfect perception."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from f2f_track.app.cli.common import (
    CAMERA_MOTIONS,
    add_force,
    add_parallel,
    poses,
    positive,
    resolve_rig,
    seed,
    usage_error,
)
from f2f_track.app.cli.servo import SERVO_COLUMNS, servo_cells
from f2f_track.app.cli.tables import Column, Table, print_table
from f2f_track.app.progress import Progress
from f2f_track.io.calib import DEFAULT_RIG
from f2f_track.io.outputs import atomic_text, check_outputs

__all__ = ["add_parser", "run", "SERVO_POSES", "grid_table", "verdict_lines"]

SERVO_POSES = ("upright_facing", "upright_away", "inverted_facing", "side_on", "prone_oblique", "prone_facing")
METHODS = ("perfect", "tracker", "kalman", "per-frame")


def add_parser(sub) -> None:
    from f2f_track.sim.servo import DIVER_MOTIONS

    bs = sub.add_parser("servo", help="the closed-loop grid: poses x noise x rigs, every method")
    bs.add_argument("--rig", type=Path, nargs="+", action="append", metavar="FILE",
                    help="a calibration file or a ROS camera_info pair; repeat for more rigs (default: the paper "
                         "rig)")  # fmt: skip
    bs.add_argument("--poses", nargs="+", default=list(SERVO_POSES), choices=poses(), help="canonical diver poses")
    bs.add_argument("--motions", nargs="+", default=["hover"], choices=tuple(DIVER_MOTIONS), help="diver motions")
    bs.add_argument("--sigma-px", type=positive, nargs="+", default=[2.0, 10.0],
                    help="detector noise levels, px at 640 px width")  # fmt: skip
    bs.add_argument("--camera-motion", nargs="+", default=["none", "odometry"], choices=CAMERA_MOTIONS,
                    help="what the tracker is told of the camera's motion")  # fmt: skip
    bs.add_argument("--duration-s", type=positive, default=40.0, help="length of each run, seconds")
    bs.add_argument("--seed", type=seed, default=1, help="random seed")
    bs.add_argument("--json", type=Path, default=None, help="write the rows as JSON here")
    add_force(bs)
    add_parallel(bs)
    bs.set_defaults(func=run)


def grid_table(rows, args) -> Table:
    """Every run of the grid: where, and its summary."""
    table = Table((Column("rig", "40"), Column("pose", "16"), Column("motion", "8"), Column("sigma", "5.0f"),
                   *SERVO_COLUMNS), [
        f"servo bench: start 3.5 m at 35 deg, {args.duration_s:g} s at 15 Hz, seed {args.seed}; 4% outliers, "
        "2% swaps, 3% dropouts, self-occlusion; face to face: < 0.3 m and < 20 deg"])  # fmt: skip
    for r in rows:
        table.add(r.rig, r.pose, r.motion, r.sigma_px, *servo_cells(r.summary.method, r.camera_motion, r.summary))
    return table


def verdict_lines(verdicts) -> list[str]:
    return ["\nagainst the perfect-perception run of the same rig, pose, motion and noise: converged (face to face",
            ">= 90 % of the second half) where it converged; face-to-face fraction within 10 % of its; frames out of",
            "view beyond its own + 2 % of the frames; the closest approach"] + [
        f"  {v['method']:10} camera motion {v['camera_motion']:9}: converged {v['converged']} of "
        f"{v['reference_converged']}, within 10 % {v['within_10pct']} of {v['runs']}, more out of view "
        f"{v['more_out_of_view']}, closest {v['min_distance_m']:.2f} m" for v in verdicts]  # fmt: skip


def run(args) -> None:
    from f2f_track.app.bench import bench_servo, servo_verdicts
    from f2f_track.sim.servo import ServoSpec

    try:  # every pose and the duration checked before the first of many runs
        for pose in args.poses:
            ServoSpec(pose=pose, duration_s=args.duration_s)
    except ValueError as exc:
        usage_error(str(exc))
    check_outputs([args.json], [p for paths in args.rig or () for p in paths], args.force)
    rigs = {Path(paths[0]).stem: resolve_rig(paths) for paths in args.rig or [[DEFAULT_RIG]]}
    n_total = len(rigs) * len(args.poses) * len(args.motions) * len(args.sigma_px) * (3 + len(args.camera_motion))
    bar = Progress()
    rows = bench_servo(rigs, args.poses, args.sigma_px, args.motions, METHODS, args.camera_motion, args.seed,
                       args.duration_s, progress=lambda d: bar("servo", d, n_total) if sys.stderr.isatty() else None,
                       scheduler=args.scheduler, workers=args.workers)  # fmt: skip
    bar.end()
    verdicts = servo_verdicts(rows, [("tracker", c) for c in args.camera_motion] + [("kalman", "none"),
                                                                                    ("per-frame", "none")])
    print_table(grid_table(rows, args), verdict_lines(verdicts))
    if args.json is not None:
        atomic_text(args.json, json.dumps([{"rig": r.rig, "pose": r.pose, "motion": r.motion, "sigma_px": r.sigma_px,
                                            "camera_motion": r.camera_motion, **vars(r.summary)} for r in rows],
                                          indent=1))  # fmt: skip
        print(f"wrote {args.json}")
