"""The ``f2f-track`` command line: parse, call one library function, print."""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path

from f2f_track.errors import F2FError

__all__ = ["main"]


def _demo(args) -> None:
    from f2f_track.demo import DEFAULT_RIG, run_demo
    from f2f_track.rig import StereoRig

    rig = StereoRig.load(args.rig or DEFAULT_RIG)
    print(f"f2f_track demo: rig {args.rig or DEFAULT_RIG.name} ({rig.size[0]}x{rig.size[1]} px, baseline "
          f"{rig.baseline_m * 100:.1f} cm), standoff {args.standoff_m} m, {args.duration_s:.0f} s per scenario; "
          "detector: Gaussian noise, 4% outliers, 2% label swaps, 3% dropouts, self-occlusion")  # fmt: skip
    print("summed setpoint error: the paper's metric, px, frames after the first second with an estimate")
    cols = ("scenario", "sigma", "method", "avail", "mean +- std", "median", "rot deg", "pos m", "ms")
    widths = (-16, 5, -10, 6, 22, 8, 7, 6, 6)
    print(" ".join(f"{c:<{-w}}" if w < 0 else f"{c:>{w}}" for c, w in zip(cols, widths, strict=True)))
    for r in run_demo(rig, duration_s=args.duration_s, standoff_m=args.standoff_m, seed=args.seed):
        for s in r.summaries:
            print(f"{r.scenario:16} {r.sigma_px:5.0f} {s.method:10} {s.availability:6.1%} "
                  f"{s.err_mean_px:10.1f} +- {s.err_std_px:9.1f} {s.err_median_px:8.1f} {s.rot_median_deg:7.1f} "
                  f"{s.pos_median_m:6.3f} {s.latency_median_ms:6.2f}")  # fmt: skip
        tracker, per_frame = r.summaries[0], r.summaries[-1]
        ratio = per_frame.err_median_px / tracker.err_median_px, per_frame.err_std_px / tracker.err_std_px
        print(f"{'':16} {'':5} {'ratio':10} per-frame / tracker: median {ratio[0]:.0f}x, std {ratio[1]:.0f}x")


def _bench(args) -> None:
    from f2f_track.bench import bench_tracker
    from f2f_track.demo import DEFAULT_RIG
    from f2f_track.rig import StereoRig

    rig = StereoRig.load(args.rig or DEFAULT_RIG)
    total = int(args.duration_s * args.rate_hz)

    def progress(done: int) -> None:
        print(f"\r  {done}/{total} frames", end="", file=sys.stderr, flush=True)

    r = bench_tracker(rig, args.duration_s, args.rate_hz, args.sigma_px, args.batch_s, not args.no_covariance,
                      progress=progress)  # fmt: skip
    print(file=sys.stderr)
    print(f"tracker bench: {r.frames} frames ({r.duration_s:.0f} s at {args.rate_hz} Hz), sigma {args.sigma_px} px, "
          f"covariance {'on' if r.covariance else 'off'}, rig {rig.size[0]}x{rig.size[1]}")  # fmt: skip
    print(f"  update()      median {r.median_ms:7.3f} ms   p99 {r.p99_ms:7.3f} ms")
    print(f"  floor (bare)  median {r.floor_median_ms:7.3f} ms   p99 {r.floor_p99_ms:7.3f} ms")
    print(f"  ratio         median {r.median_ms / r.floor_median_ms:7.1f} x     p99 {r.p99_ms / r.floor_p99_ms:7.1f} x")
    print(f"  memory        RSS {r.rss_start_mb:.1f} MiB after the window filled, {r.rss_end_mb:.1f} MiB at the end "
          f"(growth {r.rss_end_mb - r.rss_start_mb:+.1f} MiB), peak {r.peak_rss_mb:.1f} MiB")  # fmt: skip
    print(f"  batch smooth  {r.batch_frames} frames at {r.batch_fps:.0f} frames/s")


def _bench_accuracy(args) -> None:
    from f2f_track.bench import bench_accuracy
    from f2f_track.demo import DEFAULT_RIG
    from f2f_track.rig import StereoRig

    rig = StereoRig.load(args.rig or DEFAULT_RIG)
    print(f"accuracy bench: rig {rig.size[0]}x{rig.size[1]} px, standoff {args.standoff_m} m, seed {args.seed}; "
          "4% outliers, 2% swaps, 3% dropouts, self-occlusion; frames after the first second")  # fmt: skip
    print("summed setpoint error (px): median, std; rot/pos: median body-frame errors (deg, m)")
    print(f"{'sigma':>5} {'scenario':16} {'method':10} {'avail':>7} {'median':>8} {'std':>10} {'rot':>6} {'pos':>6}"
          f" {'ms med':>7} {'ms p99':>7}")  # fmt: skip
    for r in bench_accuracy(rig, args.sigma_px, args.seed, args.standoff_m):
        for s in r.summaries:
            print(f"{r.sigma_px:5.0f} {r.scenario:16} {s.method:10} {s.availability:7.1%} {s.err_median_px:8.1f} "
                  f"{s.err_std_px:10.1f} {s.rot_median_deg:6.1f} {s.pos_median_m:6.3f} {s.latency_median_ms:7.2f} "
                  f"{s.latency_p99_ms:7.2f}")  # fmt: skip
        t, pf = r.summaries[0], r.summaries[-1]
        print(f"{'':5} {'':16} {'ratios':10} per-frame/tracker median {pf.err_median_px / t.err_median_px:.1f}x, "
              f"std {pf.err_std_px / t.err_std_px:.1f}x; tracker causal/batch median "
              f"{t.err_median_px / r.batch_median_px:.2f} (batch {r.batch_median_px:.1f} px)")  # fmt: skip


def _add_rig(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--rig", type=Path, help="calibration file (default: calib/paper_640x480.yaml)")


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="f2f-track", description="Face-to-face diver tracking for underwater robots.")
    ap.add_argument("-v", "--verbose", action="store_true", help="log at DEBUG level")
    sub = ap.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="the methods side by side on generated scenarios with ground truth")
    _add_rig(demo)
    demo.add_argument("--duration-s", type=float, default=20.0, help="length of each scenario, seconds")
    demo.add_argument("--standoff-m", type=float, default=2.0, help="desired standoff distance, metres")
    demo.add_argument("--seed", type=int, default=0, help="random seed")
    demo.set_defaults(func=_demo)
    bench = sub.add_parser("bench", help="benchmarks that print figures")
    bench_sub = bench.add_subparsers(dest="target", required=True)
    bt = bench_sub.add_parser("tracker", help="update() latency vs a bare GTSAM graph, memory, batch speed")
    _add_rig(bt)
    bt.add_argument("--duration-s", type=float, default=3600.0, help="length of the generated log, seconds")
    bt.add_argument("--rate-hz", type=float, default=15.0, help="frame rate, Hz")
    bt.add_argument("--sigma-px", type=float, default=10.0, help="detector noise per axis, pixels")
    bt.add_argument("--batch-s", type=float, default=60.0, help="length of the log smoothed in batch, seconds")
    bt.add_argument("--no-covariance", action="store_true", help="do not compute the pose covariance per update")
    bt.set_defaults(func=_bench)
    ba = bench_sub.add_parser("accuracy", help="every method on every scenario against ground truth")
    _add_rig(ba)
    ba.add_argument("--sigma-px", type=float, nargs="+", default=[2.0, 10.0], help="detector noise levels, px")
    ba.add_argument("--seed", type=int, default=1, help="scenario seed")
    ba.add_argument("--standoff-m", type=float, default=2.0, help="desired standoff distance, metres")
    ba.set_defaults(func=_bench_accuracy)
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
