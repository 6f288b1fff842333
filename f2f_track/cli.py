"""The ``f2f-track`` command line: parse, call one library function, print."""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path

from f2f_track.errors import F2FError

__all__ = ["main"]


def _demo(args) -> None:
    from f2f_track.demo import DEFAULT_RIG, run_per_frame_demo
    from f2f_track.rig import StereoRig

    rig = StereoRig.load(args.rig or DEFAULT_RIG)
    print(f"per-frame method (Kutzke et al. 2024), rig {args.rig or DEFAULT_RIG.name}: {rig.size[0]}x{rig.size[1]} px, "
          f"baseline {rig.baseline_m * 100:.1f} cm; diver swaying at {args.distance_m} m, "
          f"standoff {args.standoff_m} m, {args.duration_s} s at {args.rate_hz} Hz")  # fmt: skip
    header = ("sigma_px", "frames", "avail", "summed setpoint err px: mean +- std", "median", "rot err deg")
    print(" ".join(f"{h:>{w}}" for h, w in zip(header, (8, 6, 6, 36, 8, 11), strict=True)))
    for r in run_per_frame_demo(rig, duration_s=args.duration_s, rate_hz=args.rate_hz,
                                distance_m=args.distance_m, standoff_m=args.standoff_m, seed=args.seed):  # fmt: skip
        print(
            f"{r.sigma_px:8.1f} {r.frames:6d} {r.available / r.frames:6.1%} "
            f"{r.err_mean_px:25.2f} +- {r.err_std_px:8.2f} {r.err_median_px:8.2f} {r.rot_median_deg:11.2f}"
        )


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="f2f-track", description="Face-to-face diver tracking for underwater robots.")
    ap.add_argument("-v", "--verbose", action="store_true", help="log at DEBUG level")
    sub = ap.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="run the methods on a generated sequence and print their errors")
    demo.add_argument("--rig", type=Path, help="calibration file (default: calib/paper_640x480.yaml)")
    demo.add_argument("--duration-s", type=float, default=20.0, help="sequence length, seconds")
    demo.add_argument("--rate-hz", type=float, default=15.0, help="frame rate, Hz")
    demo.add_argument("--distance-m", type=float, default=2.5, help="diver's distance from the camera, metres")
    demo.add_argument("--standoff-m", type=float, default=2.0, help="desired standoff distance, metres")
    demo.add_argument("--seed", type=int, default=0, help="random seed")
    demo.set_defaults(func=_demo)
    return ap


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    logging.basicConfig(
        level=logging.DEBUG if args.verbose else logging.WARNING, format="%(levelname)s %(name)s: %(message)s"
    )
    try:
        args.func(args)
    except F2FError as exc:
        print(f"f2f-track: error: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
