"""``f2f-track table1``: the paper's Table I protocol, the per-frame method against the tracker."""

from __future__ import annotations

from f2f_track.app.cli.common import add_rig, count, positive, resolve_rig, seed
from f2f_track.app.cli.tables import Column, Table, print_table

__all__ = ["add_parser", "run", "table1_table"]


def add_parser(sub) -> None:
    t1 = sub.add_parser("table1", help="the paper's Table I protocol: per-frame vs tracker")
    add_rig(t1)
    t1.add_argument("--sigma-px", type=positive, default=10.0, help="detector noise per axis, pixels at 640 px width")
    t1.add_argument("--frames", type=count, default=50, help="frames per pose and distance")
    t1.add_argument("--standoff-m", type=positive, default=2.0, help="desired standoff distance, metres")
    t1.add_argument("--seed", type=seed, default=0, help="random seed")
    t1.set_defaults(func=run)


def _cell(mean: float, std: float, n: int) -> str:
    return f"{mean:14.1f} +- {std:12.1f} (n={n:2d})"


def table1_table(cells, rig, sigma_px: float, frames: int) -> Table:
    """Three rows a pose (per-frame, tracker, their ratio), a column a distance."""
    from f2f_track.app.table1 import DISTANCES_M, PAPER_POSES

    table = Table((Column("pose", "16"), Column("method", "9"),
                   *(Column(f"{d:g} m", "", head="^38", gap=" | ") for d in DISTANCES_M)), [
        f"Table I protocol (Kutzke et al. 2024): six poses x {', '.join(f'{d:g}' for d in DISTANCES_M)} m x "
        f"{frames} frames at 15 Hz; rig {rig.size[0]}x{rig.size[1]} px, baseline {rig.baseline_m * 100:.1f} cm; "
        f"detector sigma {sigma_px:g} px with outliers, swaps, dropouts",
        "summed setpoint error, px: mean +- std over the frames with an estimate (n); ratio = per-frame / tracker"])
    for pose in PAPER_POSES:
        mine = [c for c in cells if c.pose == pose]
        table.add(pose, "per-frame", *(_cell(c.per_frame_mean_px, c.per_frame_std_px, c.per_frame_frames)
                                       for c in mine))  # fmt: skip
        table.add("", "tracker", *(_cell(c.tracker_mean_px, c.tracker_std_px, c.tracker_frames) for c in mine))
        table.add("", "ratio", *(f"{f'{c.ratio:.1f}x' if c.per_frame_frames else 'no per-frame estimate':^38}"
                                 for c in mine))  # fmt: skip
    return table


def run(args) -> None:
    from f2f_track.app.table1 import run_table1

    rig = resolve_rig(args.rig)
    cells = run_table1(rig, args.sigma_px, args.frames, standoff_m=args.standoff_m, seed=args.seed)
    print_table(table1_table(cells, rig, args.sigma_px, args.frames))
