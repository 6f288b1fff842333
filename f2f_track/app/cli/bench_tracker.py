"""``f2f-track bench tracker``: update latency against a bare GTSAM graph, memory, batch speed."""

from __future__ import annotations

from f2f_track.app.cli.common import add_rig, positive, resolve_rig
from f2f_track.app.progress import Progress

__all__ = ["add_parser", "run", "report_lines"]


def add_parser(sub) -> None:
    bt = sub.add_parser("tracker", help="update() latency vs a bare GTSAM graph, memory, batch speed")
    add_rig(bt)
    bt.add_argument("--duration-s", type=positive, default=3600.0, help="length of the generated log, seconds")
    bt.add_argument("--rate-hz", type=positive, default=15.0, help="frame rate, Hz")
    bt.add_argument("--sigma-px", type=positive, default=10.0, help="detector noise per axis, pixels at 640 px width")
    bt.add_argument("--batch-s", type=positive, default=60.0, help="length of the log smoothed in batch, seconds")
    bt.add_argument("--no-covariance", action="store_true", help="do not compute the pose covariance per update")
    bt.add_argument("--camera-motion", action="store_true",
                    help="give the tracker the hovering robot's motion every frame (camera_motion)")  # fmt: skip
    bt.set_defaults(func=run)


def report_lines(r, rig, rate_hz: float, sigma_px: float) -> list[str]:
    """The figures of a :class:`~f2f_track.app.bench.TrackerBench`."""
    return [
        f"tracker bench: {r.frames} frames ({r.duration_s:.0f} s at {rate_hz} Hz), sigma {sigma_px} px, "
        f"covariance {'on' if r.covariance else 'off'}, camera motion {'given' if r.camera_motion else 'not given'}, "
        f"rig {rig.size[0]}x{rig.size[1]}",
        f"  update()      median {r.median_ms:7.3f} ms   p99 {r.p99_ms:7.3f} ms",
        f"  floor (bare)  median {r.floor_median_ms:7.3f} ms   p99 {r.floor_p99_ms:7.3f} ms",
        f"  ratio         median {r.median_ms / r.floor_median_ms:7.1f} x     p99 {r.p99_ms / r.floor_p99_ms:7.1f} x",
        f"  memory        RSS {r.rss_start_mb:.1f} MiB after the window filled, {r.rss_end_mb:.1f} MiB at the end "
        f"(growth {r.rss_end_mb - r.rss_start_mb:+.1f} MiB), peak {r.peak_rss_mb:.1f} MiB",
        f"  batch smooth  {r.batch_frames} frames at {r.batch_fps:.0f} frames/s",
    ]  # fmt: skip


def run(args) -> None:
    from f2f_track.app.bench import bench_tracker

    rig = resolve_rig(args.rig)
    total = int(args.duration_s * args.rate_hz)
    bar = Progress()
    r = bench_tracker(rig, args.duration_s, args.rate_hz, args.sigma_px, args.batch_s, not args.no_covariance,
                      progress=lambda done: bar("tracker", done, total), camera_motion=args.camera_motion)  # fmt: skip
    bar.end()
    for line in report_lines(r, rig, args.rate_hz, args.sigma_px):
        print(line)
