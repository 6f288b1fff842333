"""``f2f-track import-dlc``: a DeepLabCut CSV/H5 pair as an f2f_track log."""

from __future__ import annotations

from pathlib import Path

from f2f_track.app.cli.common import add_force, add_rig, resolve_rig
from f2f_track.app.cli.replay import add_dlc_options
from f2f_track.io.outputs import check_outputs

__all__ = ["add_parser", "run"]


def add_parser(sub) -> None:
    im = sub.add_parser("import-dlc", help="convert a DeepLabCut CSV/H5 pair into an f2f_track log")
    im.add_argument("left", type=Path, help="left camera's DeepLabCut output (.csv or .h5)")
    im.add_argument("right", type=Path, help="right camera's DeepLabCut output (.csv or .h5)")
    im.add_argument("--out", type=Path, required=True, help="log to write (.jsonl)")
    add_force(im)
    add_rig(im, default="none: the log carries no rig, and replay then needs --rig")
    add_dlc_options(im)
    im.set_defaults(func=run)


def run(args) -> None:
    from f2f_track.io.deeplabcut import import_dlc_pair
    from f2f_track.io.log import write_log

    check_outputs([args.out], [args.left, args.right, args.timestamps, *(args.rig or ())], args.force)
    rig = resolve_rig(args.rig) if args.rig is not None else None
    log = import_dlc_pair(args.left, args.right, args.bodyparts, args.rate_hz, args.timestamps, rig=rig,
                          individual=args.individual)  # fmt: skip
    write_log(args.out, log)
    print(f"wrote {len(log)} frames ({log.t_s[-1] - log.t_s[0]:.1f} s) to {args.out}")
