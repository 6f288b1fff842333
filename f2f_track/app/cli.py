"""The ``f2f-track`` command line: parse, call one library function, print."""

from __future__ import annotations

import argparse
import contextlib
import json
import logging
import math
import sys
from pathlib import Path

import numpy as np

from f2f_track.app.progress import Progress as _Progress
from f2f_track.detect import DEFAULT_MODEL, RENDER_MODEL, load_detector
from f2f_track.errors import F2FError
from f2f_track.io import load_rig
from f2f_track.io.outputs import atomic_image, atomic_text, check_bag_output, check_output_folder, check_outputs

__all__ = ["main"]


def _load_rig(paths):
    """The rig of ``--rig``: one file, or a ROS camera_info pair (left, right)."""
    from f2f_track.io.calib import DEFAULT_RIG

    return load_rig(*(paths or [DEFAULT_RIG]))


def _print_unlabelled(report) -> None:
    print(f"replay: {report.source}: {report.frames} frames, {report.duration_s:.1f} s; standoff "
          f"{report.standoff_m} m; no ground truth and no reference: what the runs show, frames after "
          f"{report.settle_s:g} s")  # fmt: skip
    print("jitter: summed setpoint change between consecutive frames, px; twist: plain IBVS law, gain 0.5")
    print(f"{'method':15} {'avail':>7} {'jitter med':>10} {'p95':>7} {'|v| m/s med':>11} {'p95':>6} "
          f"{'|w| rad/s med':>13} {'p95':>6} {'ms med':>7} {'ms p99':>7}  seconds per status")  # fmt: skip
    for name, u in report.unlabelled.items():
        per = ", ".join(f"{k} {v:.1f}" for k, v in sorted(u.seconds_per_status.items()))
        print(f"{name:15} {u.availability:7.1%} {u.jitter_px_median:10.1f} {u.jitter_px_p95:7.1f} "
              f"{u.speed_m_per_s_median:11.3f} {u.speed_m_per_s_p95:6.3f} {u.rate_rad_per_s_median:13.3f} "
              f"{u.rate_rad_per_s_p95:6.3f} {u.latency_ms_median:7.2f} {u.latency_ms_p99:7.2f}  {per}")  # fmt: skip


def _print_replay(report) -> None:
    if not report.scored:
        return _print_unlabelled(report)
    print(f"replay: {report.source}: {report.frames} frames, {report.duration_s:.1f} s; "
          f"standoff {report.standoff_m} m; scored against the {report.against}, "
          f"frames after {report.settle_s:g} s")  # fmt: skip
    print("summed setpoint error (the paper's metric), px; rot/pos: median body-frame error (deg, m)")
    cols = ("method", "avail", "mean +- std", "median", "rot deg", "pos m", "ms med", "ms p99", "frames/s", "rejected")
    widths = (-15, 7, 22, 8, 7, 6, 7, 7, 9, 8)
    print(" ".join(f"{c:<{-w}}" if w < 0 else f"{c:>{w}}" for c, w in zip(cols, widths, strict=True)))
    for s in report.summaries.values():
        print(f"{s.method:15} {s.availability:7.1%} {s.err_mean_px:10.1f} +- {s.err_std_px:9.1f} "
              f"{s.err_median_px:8.1f} {s.rot_median_deg:7.1f} {s.pos_median_m:6.3f} "
              f"{s.latency_median_ms:7.2f} {s.latency_p99_ms:7.2f} {s.frames_per_s:9.0f} {s.rejected:8d}")  # fmt: skip
    if "tracker" in report.summaries and "per-frame" in report.summaries:
        t, pf = report.summaries["tracker"], report.summaries["per-frame"]
        line = (f"per-frame / tracker: median {pf.err_median_px / t.err_median_px:.1f}x, "
                f"std {pf.err_std_px / t.err_std_px:.1f}x")  # fmt: skip
        if "tracker (batch)" in report.summaries:
            b = report.summaries["tracker (batch)"]
            line += f"; tracker causal / batch: median {t.err_median_px / b.err_median_px:.2f}"
        print(line)
    if np.isfinite(report.floor_median_px) and "tracker" in report.summaries:
        t = report.summaries["tracker"]
        print(f"rigid floor (the setpoint of the log's mean body-frame shape against each frame's): median "
              f"{report.floor_median_px:.1f} px; tracker / floor {t.err_median_px / report.floor_median_px:.2f}")


def _replay_one(log, rig, args, out_dir) -> None:
    from f2f_track.app.replay import read_reference, replay, write_outputs

    reference = read_reference(args.reference) if getattr(args, "reference", None) else None
    bar = _Progress(min_total=1000)
    report = replay(log, rig, args.methods, args.standoff_m, args.sigma_px, reference, progress=bar)
    bar.end()
    _print_replay(report)
    if out_dir is not None:
        written = write_outputs(report, log, rig, out_dir, plots=not getattr(args, "no_plots", False))
        print(f"wrote {', '.join(p.name for p in written)} to {out_dir}")


def _check_replay_outputs(args, out_dir, inputs) -> None:
    from f2f_track.app.replay import output_names

    if out_dir is not None and not getattr(args, "no_plots", False):
        from f2f_track.app.plots import require

        require()
    if out_dir is not None:
        check_output_folder(out_dir, output_names(args.methods, not getattr(args, "no_plots", False)), inputs,
                            args.force)  # fmt: skip


def _replay_many(args) -> None:
    """``replay DIR_OR_GLOB``: every log, on Dask (app.parallel), one merged table and JSON."""
    from f2f_track.app.parallel import run_tasks
    from f2f_track.app.replay import log_paths, merged_json, output_names, replay_file
    from f2f_track.errors import LogFormatError
    from f2f_track.io.outputs import atomic_text

    if args.reference is not None or args.dlc is not None:
        raise LogFormatError("--reference and --dlc take one log, not a folder or a pattern")
    paths = log_paths(args.log)
    plots = not args.no_plots
    if args.out is not None:
        if plots:
            from f2f_track.app.plots import require

            require()
        check_output_folder(args.out, ["replay.json"], paths, args.force)
        for p in paths:
            check_output_folder(args.out / p.stem, output_names(args.methods, plots), paths, args.force)
    tasks = [(p, args.rig, tuple(args.methods), args.standoff_m, args.sigma_px,
              None if args.out is None else args.out / p.stem, plots) for p in paths]  # fmt: skip
    bar = _Progress(min_total=1, unit="logs")
    reports = run_tasks(replay_file, tasks, [str(p) for p in paths], args.scheduler, args.workers,
                        progress=lambda done: bar("replayed", done, len(paths)))  # fmt: skip
    bar.end()
    _print_many(reports)
    if args.out is not None:
        atomic_text(args.out / "replay.json", json.dumps(merged_json(reports), indent=1))
        print(f"wrote replay.json and one folder per log ({len(paths)}) to {args.out}")


def _print_many(reports) -> None:
    print(f"replay: {len(reports)} logs; summed setpoint error (px) against each log's truth, frames after "
          f"{reports[0].settle_s:g} s; unlabelled logs: jitter (px) instead")  # fmt: skip
    print(f"{'log':28} {'method':15} {'frames':>6} {'avail':>7} {'median':>8} {'mean':>8} {'rot deg':>7} "
          f"{'pos m':>6} {'ms med':>7}")  # fmt: skip
    for r in reports:
        name = Path(r.source).stem[:28]
        for m, s in r.summaries.items():
            med, mean = s.err_median_px, s.err_mean_px
            if not r.scored and r.unlabelled and m in r.unlabelled:
                med, mean = r.unlabelled[m].jitter_px_median, float("nan")
            print(f"{name:28} {m:15} {r.frames:6d} {s.availability:7.1%} {med:8.1f} {mean:8.1f} "
                  f"{s.rot_median_deg:7.1f} {s.pos_median_m:6.3f} {s.latency_median_ms:7.2f}")  # fmt: skip


def _add_parallel(parser) -> None:
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="'serial' (here, one task after another), or a Dask scheduler's address "
                             "(tcp://host:8786); default: a Dask LocalCluster on this machine")  # fmt: skip
    parser.add_argument("--workers", type=_count,
                        help="LocalCluster worker processes (default: one per CPU core)")


def _replay(args) -> None:
    from f2f_track.errors import LogFormatError
    from f2f_track.io.deeplabcut import import_dlc_pair
    from f2f_track.io.log import read_log

    if (args.log is None) == (args.dlc is None):
        raise LogFormatError("give a LOG or --dlc LEFT RIGHT, not both")
    if args.log is not None and (args.log.is_dir() or any(c in str(args.log) for c in "*?[")):
        return _replay_many(args)
    _check_replay_outputs(args, args.out, [args.log, *(args.dlc or ()), args.reference, args.timestamps])
    if args.log is not None:
        log = read_log(args.log)
    else:
        log = import_dlc_pair(*args.dlc, bodyparts=args.bodyparts, rate_hz=args.rate_hz, timestamps=args.timestamps,
                              individual=args.individual)  # fmt: skip
    if args.rig is None and log.rig is None:
        raise LogFormatError(f"{log.source}: the log carries no rig; give --rig")
    rig = _load_rig(args.rig) if args.rig is not None else log.rig
    if log.rig is not None and args.rig is not None and log.rig.size != rig.size:
        logging.getLogger(__name__).warning("--rig image size %s differs from the log's %s", rig.size, log.rig.size)
    _replay_one(log, rig, args, args.out)


def _import_dlc(args) -> None:
    from f2f_track.io.deeplabcut import import_dlc_pair
    from f2f_track.io.log import write_log

    check_outputs([args.out], [args.left, args.right, args.timestamps, *(args.rig or ())], args.force)
    rig = _load_rig(args.rig) if args.rig is not None else None
    log = import_dlc_pair(args.left, args.right, args.bodyparts, args.rate_hz, args.timestamps, rig=rig,
                          individual=args.individual)  # fmt: skip
    write_log(args.out, log)
    print(f"wrote {len(log)} frames ({log.t_s[-1] - log.t_s[0]:.1f} s) to {args.out}")


def _simulate(args) -> None:
    import dataclasses

    from f2f_track.io.log import write_log
    from f2f_track.sim.detector import DetectorModel
    from f2f_track.sim.scenarios import SCENARIOS, make_scenario

    unknown = [n for n in args.scenarios if n not in SCENARIOS]
    if unknown:
        _usage_error(f"unknown scenario(s) {unknown}; expected some of {list(SCENARIOS)}")

    names = ([f"{args.bvh.stem}_{pose}.jsonl" for pose in args.pose] if args.bvh is not None
             else [f"{name}.jsonl" for name in args.scenarios or list(SCENARIOS)])  # fmt: skip
    check_output_folder(args.out, names, [args.bvh, *(args.rig or ())], args.force)
    rig = _load_rig(args.rig)
    args.out.mkdir(parents=True, exist_ok=True)
    if args.bvh is not None:
        from f2f_track.sim.mocap import mocap_scenario

        for pose in args.pose:
            sc = mocap_scenario(args.bvh, rig, pose, DetectorModel(sigma_px=args.sigma_px), args.seed,
                                args.duration_s or 30.0, args.rate_hz, args.distance_m)  # fmt: skip
            path = args.out / f"{args.bvh.stem}_{pose}.jsonl"
            write_log(path, sc.to_log({"sigma_px": args.sigma_px, "seed": args.seed, "rate_hz": args.rate_hz,
                                       "bvh": str(args.bvh), "pose": pose}))  # fmt: skip
            print(f"wrote {path}: {sc.t_s.size} frames, {sc.t_s[-1]:.1f} s, {args.bvh.name} as {pose}, "
                  f"sigma {args.sigma_px} px, seed {args.seed}")  # fmt: skip
        return
    for name in args.scenarios or list(SCENARIOS):
        spec = SCENARIOS[name]
        spec = dataclasses.replace(spec, duration_s=args.duration_s or spec.duration_s, rate_hz=args.rate_hz)
        sc = make_scenario(spec, rig, DetectorModel(sigma_px=args.sigma_px), seed=args.seed)
        path = args.out / f"{name}.jsonl"
        write_log(path, sc.to_log({"sigma_px": args.sigma_px, "seed": args.seed, "rate_hz": args.rate_hz}))
        print(f"wrote {path}: {sc.t_s.size} frames, {sc.t_s[-1]:.1f} s, sigma {args.sigma_px} px, seed {args.seed}")


def _table1(args) -> None:
    from f2f_track.app.table1 import DISTANCES_M, PAPER_POSES, run_table1

    rig = _load_rig(args.rig)
    cells = run_table1(rig, args.sigma_px, args.frames, standoff_m=args.standoff_m, seed=args.seed)
    print(f"Table I protocol (Kutzke et al. 2024): six poses x {', '.join(f'{d:g}' for d in DISTANCES_M)} m x "
          f"{args.frames} frames at 15 Hz; rig {rig.size[0]}x{rig.size[1]} px, baseline {rig.baseline_m * 100:.1f} cm; "
          f"detector sigma {args.sigma_px:g} px with outliers, swaps, dropouts")  # fmt: skip
    print("summed setpoint error, px: mean +- std over the frames with an estimate (n); ratio = per-frame / tracker")
    head = "".join(f" | {f'{d:g} m':^38}" for d in DISTANCES_M)
    print(f"{'pose':16} {'method':9}{head}")
    for row in PAPER_POSES:
        mine = [c for c in cells if c.pose == row]
        pf = "".join(f" | {c.per_frame_mean_px:14.1f} +- {c.per_frame_std_px:12.1f} (n={c.per_frame_frames:2d})"
                     for c in mine)  # fmt: skip
        tr = "".join(
            f" | {c.tracker_mean_px:14.1f} +- {c.tracker_std_px:12.1f} (n={c.tracker_frames:2d})" for c in mine
        )
        ratio = "".join(f" | {f'{c.ratio:.1f}x' if c.per_frame_frames else 'no per-frame estimate':^38}" for c in mine)
        print(f"{row:16} {'per-frame':9}{pf}\n{'':16} {'tracker':9}{tr}\n{'':16} {'ratio':9}{ratio}")


def _track(args) -> None:
    from f2f_track.app.image_replay import track_images
    from f2f_track.errors import ImageError
    from f2f_track.io.images import folder_pairs, video_pairs
    from f2f_track.tracker import Tracker

    check_output_folder(args.out, ["log.jsonl", "tracker.tum"], [args.left, args.right, args.bag, args.model],
                        args.force)  # fmt: skip
    check_outputs([args.overlay_video], [args.left, args.right, args.bag], args.force)
    if args.out_bag is not None:
        if args.bag is None:
            raise ImageError("--out-bag needs --bag")
        check_bag_output(args.out_bag, [args.bag], args.force)
    if args.bag is not None:
        from f2f_track.ros.bag import BagPairs, info_topic, rig_from_bag

        if not (args.left_topic and args.right_topic):
            raise ImageError("--bag needs --left-topic and --right-topic")
        frames = BagPairs(args.bag, args.left_topic, args.right_topic)
        if args.rig is None:
            infos = args.info_topics or (info_topic(args.left_topic), info_topic(args.right_topic))
            rig = rig_from_bag(args.bag, *infos)
        else:
            rig = _load_rig(args.rig)
    elif args.left is None or args.right is None:
        raise ImageError("give --left and --right (image folders or videos), or --bag")
    else:
        rig = _load_rig(args.rig)
        frames = folder_pairs(args.left, args.right, args.rate_hz) if args.left.is_dir() else \
            video_pairs(args.left, args.right, args.rate_hz)  # fmt: skip
    detector = load_detector(args.model)
    args.out.mkdir(parents=True, exist_ok=True)
    log_path = args.out / "log.jsonl"
    result_bag = contextlib.nullcontext()
    if args.out_bag is not None:
        from f2f_track.ros import RosFrames
        from f2f_track.ros.bag import ResultBag

        cam2vehicle = np.eye(4) if args.cam2vehicle is None else np.reshape(args.cam2vehicle, (4, 4))
        result_bag = ResultBag(args.out_bag, RosFrames(cam2vehicle=cam2vehicle))
    bar = _Progress()
    tracker = Tracker(rig, standoff_m=args.standoff_m, sigma_px=args.sigma_px, pcutoff=detector.card.pcutoff)
    overlays = args.out / "overlays" if args.overlays else None
    with result_bag as bag:  # written whole, or dropped if tracking fails
        counts = track_images(frames, rig, detector, log_path, tracker, overlays, lambda done: bar("tracked", done),
                              args.overlay_video, args.rate_hz, args.out / "tracker.tum", bag)  # fmt: skip
    bar.end(counts["frames"])
    unpaired = getattr(frames, "unpaired", 0)
    print(f"tracked {counts['frames']} stereo frames with {args.model}: {counts['estimates']} estimates "
          f"({', '.join(f'{k} {v}' for k, v in counts.items() if k not in ('frames', 'estimates'))}); "
          f"{unpaired} unpaired images skipped; log {log_path} (detections, estimates, IBVS twist), "
          f"{args.out / 'tracker.tum'}")  # fmt: skip
    if args.out_bag is not None:
        print(f"wrote {args.out_bag} (rosbag2, MCAP): " + ", ".join(f"{k} {v}" for k, v in result_bag.counts.items()))


def _demo_images(args) -> None:
    import dataclasses

    from f2f_track.app.image_replay import draw_overlay
    from f2f_track.app.render_eval import detect_dive
    from f2f_track.io.log import write_log
    from f2f_track.sim.detector import DetectorModel
    from f2f_track.sim.scenarios import SCENARIOS, make_scenario
    from f2f_track.tracker import Tracker

    out = args.out / f"images_{args.scenario}"
    _check_replay_outputs(args, out, [args.model])
    check_output_folder(out, ["log.jsonl"], [args.model], args.force)
    rig = _load_rig(None)
    detector = load_detector(args.model)
    spec = dataclasses.replace(SCENARIOS[args.scenario], duration_s=args.duration_s)
    scenario = make_scenario(spec, rig, DetectorModel(), seed=args.seed)
    out = args.out / f"images_{args.scenario}"
    (out / "overlays").mkdir(parents=True, exist_ok=True)
    tracker = Tracker(rig, standoff_m=args.standoff_m, sigma_px=args.sigma_px, pcutoff=detector.card.pcutoff)
    bar = _Progress()

    def overlay(j, frame, left, right):
        est = tracker.update(frame.t_s, left, right)
        drawn = draw_overlay(frame.left, left, est, tracker.config.noise.pcutoff, (frame.right, right))
        atomic_image(out / "overlays" / f"{j:06d}.png", drawn)
        if j % 30 == 0:
            bar("rendered", j, scenario.t_s.size)

    log, seconds, errors = detect_dive(detector, scenario, seed=args.seed, frame_callback=overlay)
    bar.end()
    write_log(out / "log.jsonl", log)
    print(f"f2f_track demo --images: {scenario.t_s.size} stereo frames of a rendered {args.scenario} dive "
          f"({args.duration_s:.0f} s), detected by {args.model.name} at {np.median(seconds) * 1e3:.0f} ms per stereo "
          f"pair; overlays and log in {out}")  # fmt: skip
    found = np.isfinite(errors)  # NaN: no person found in that view
    summary = "none found"
    if found.any():
        summary = (f"{found.sum()} found, mean error {errors[found].mean():.1f} px, median "
                   f"{np.median(errors[found]):.1f} px (raw {rig.size[0]}x{rig.size[1]} pixels)")  # fmt: skip
    print(f"detector on the {errors.size} keypoints visible in the renders: {summary}")
    _replay_one(log, rig, args, out)


def _demo(args) -> None:
    from f2f_track.app.demo import DEMO_LOGS
    from f2f_track.io.log import read_log

    if args.images:
        _demo_images(args)
        return
    print("f2f_track demo: the shipped logs replayed through the tracker, the Kalman baseline and the per-frame "
          "method (simulated dives with ground truth; `f2f-track simulate` made them)")  # fmt: skip
    for path in DEMO_LOGS:
        _check_replay_outputs(args, args.out / path.stem, [path])
    for path in DEMO_LOGS:
        log = read_log(path)
        print()
        _replay_one(log, log.rig, args, args.out / path.stem)


def _bench(args) -> None:
    from f2f_track.app.bench import bench_tracker

    rig = _load_rig(args.rig)
    total = int(args.duration_s * args.rate_hz)
    bar = _Progress()
    r = bench_tracker(rig, args.duration_s, args.rate_hz, args.sigma_px, args.batch_s, not args.no_covariance,
                      progress=lambda done: bar("tracker", done, total), camera_motion=args.camera_motion)  # fmt: skip
    bar.end()
    print(f"tracker bench: {r.frames} frames ({r.duration_s:.0f} s at {args.rate_hz} Hz), sigma {args.sigma_px} px, "
          f"covariance {'on' if r.covariance else 'off'}, camera motion {'given' if r.camera_motion else 'not given'}, "
          f"rig {rig.size[0]}x{rig.size[1]}")  # fmt: skip
    print(f"  update()      median {r.median_ms:7.3f} ms   p99 {r.p99_ms:7.3f} ms")
    print(f"  floor (bare)  median {r.floor_median_ms:7.3f} ms   p99 {r.floor_p99_ms:7.3f} ms")
    print(f"  ratio         median {r.median_ms / r.floor_median_ms:7.1f} x     p99 {r.p99_ms / r.floor_p99_ms:7.1f} x")
    print(f"  memory        RSS {r.rss_start_mb:.1f} MiB after the window filled, {r.rss_end_mb:.1f} MiB at the end "
          f"(growth {r.rss_end_mb - r.rss_start_mb:+.1f} MiB), peak {r.peak_rss_mb:.1f} MiB")  # fmt: skip
    print(f"  batch smooth  {r.batch_frames} frames at {r.batch_fps:.0f} frames/s")


def _bench_mocap(args, rig) -> None:
    from f2f_track.app.bench import bench_mocap, mocap_verdicts
    from f2f_track.io.bvh import read_bvh

    for path in args.bvh:  # a bad take fails before the table starts
        read_bvh(path)

    print(f"accuracy bench on motion capture: rig {rig.size[0]}x{rig.size[1]} px, standoff {args.standoff_m} m, "
          f"seed {args.seed}, {args.duration_s:g} s per run; 4% outliers, 2% swaps, 3% dropouts, "
          "self-occlusion")  # fmt: skip
    print("summed setpoint error (px) against the instantaneous truth, median after the first second; floor: the")
    print("take's rigid floor (its mean body-frame shape); shape: the tracker's learned shoulder / hip width, torso")
    print("length and neck-to-nose-bridge distance against the take's mean, relative error; data: what the data alone")
    print("allow (a prior-free shape with the true body frame known), trk/bound: the tracker against max(floor, data)")
    print(f"{'take':34} {'pose':16} {'sigma':>5} {'tracker':>8} {'floor':>7} {'trk/floor':>9} {'data':>7} "
          f"{'trk/bound':>9} {'per-frame':>10} {'pf/trk':>7} {'kalman':>8} {'avail':>7} {'shoulders':>9} {'hips':>6} "
          f"{'torso':>6} {'head':>6}")  # fmt: skip
    n = len(args.bvh) * len(args.poses) * len(args.sigma_px)
    bar = _Progress(unit="runs")
    rows = bench_mocap(rig, args.bvh, args.poses, args.sigma_px, args.seed, args.standoff_m, args.duration_s,
                       args.scheduler, args.workers, progress=lambda d: bar("mocap", d, n))  # fmt: skip
    bar.end()
    for r in rows:
        t, k, pf = r.summaries
        e = r.shape_rel_err
        bound = max(r.floor_median_px, r.data_bound_median_px)
        print(f"{r.take:34} {r.pose:16} {r.sigma_px:5.0f} {t.err_median_px:8.1f} {r.floor_median_px:7.1f} "
              f"{t.err_median_px / r.floor_median_px:9.2f} {r.data_bound_median_px:7.1f} "
              f"{t.err_median_px / bound:9.2f} {pf.err_median_px:10.1f} "
              f"{pf.err_median_px / t.err_median_px:7.1f} {k.err_median_px:8.1f} {t.availability:7.1%} "
              f"{e['shoulder_width']:+9.1%} {e['hip_width']:+6.1%} {e['torso_length']:+6.1%} "
              f"{e['neck_to_nose_bridge']:+6.1%}")  # fmt: skip
    verdicts = mocap_verdicts(rows)
    for v in verdicts:  # issue 11's figures (1.5x the floor at 2 px, 2x at 10 px, ...) and the bound
        print(f"{v['sigma_px']:g} px: tracker within {v['factor']}x of the floor in {v['within_floor']} of "
              f"{v['runs']} (median ratio {v['median_trk_over_floor']:.2f}); the data alone in "
              f"{v['data_within_floor']}; the tracker within {v['factor']}x of max(floor, data) in "
              f"{v['within_bound']}; per-frame >= 10x the tracker in {v['per_frame_10x']} (median ratio "
              f"{v['median_per_frame_over_trk']:.1f}); shoulders, hips and "
              f"torso within {v['shape_tol']:.0%} in {v['shape_within']} (the median over the run in "
              f"{v['shape_median_within']}; the data alone in {v['data_shape_within']}; the median where the data "
              f"are in {v['shape_median_within_shown']}); available >= 99% in {v['available_99']}")  # fmt: skip
    _print_unavailable(rows)
    _write_rows_json(args.json, rows, verdicts=verdicts)


def _print_unavailable(rows, below: float = 0.99) -> None:
    """The rows whose tracker is available less than ``below`` of the time, and why."""
    low = [r for r in rows if not r.summaries[0].availability >= below]
    print(f"tracker available >= {below:.0%} in {len(rows) - len(low)} of {len(rows)} runs" + ("" if not low else
          "; the others (seconds after the first per status; initialisations, losses, mirror flips done/refused):"))
    for r in low:
        where = ", ".join(f"{k} {v:.1f} s" for k, v in r.unavailable_s.items()) or "-"
        e = r.events
        print(f"  {r.take:34} {r.pose:16} {r.sigma_px:3.0f} px {r.summaries[0].availability:6.1%}: {where}; "
              f"{e.get('initializations', 0)} init, {e.get('lost', 0)} lost, "
              f"{e.get('mirror_flips', 0)}/{e.get('mirror_flips_refused', 0)} flips")  # fmt: skip


def _write_rows_json(path, rows, **extra) -> None:
    """A bench's rows as ``{"rows": [...], "timing": [...]}``: the results without any wall-clock
    figure (the same for a serial and a parallel run), and the timings apart, row by row;
    ``extra``: more top-level entries (JSON-ready), e.g. a bench's verdicts."""
    if path is None:
        return
    from dataclasses import fields, is_dataclass

    from f2f_track.app.replay import TIMING_FIELDS

    def plain(v):
        if is_dataclass(v):
            return {f.name: plain(getattr(v, f.name)) for f in fields(v) if f.name not in TIMING_FIELDS}
        if isinstance(v, tuple | list):
            return [plain(x) for x in v]
        if isinstance(v, dict):
            return {k: plain(x) for k, x in v.items()}
        if isinstance(v, float) and not math.isfinite(v):
            return None
        return v.item() if isinstance(v, np.generic) else v

    timing = [[{"method": s.method, **{k: plain(getattr(s, k)) for k in TIMING_FIELDS if hasattr(s, k)}}
               for s in getattr(r, "summaries", ())] for r in rows]  # fmt: skip
    atomic_text(path, json.dumps({"rows": [plain(r) for r in rows], "timing": timing, **plain(extra)}, indent=1))
    print(f"wrote {path}")


def _bench_accuracy(args) -> None:
    from f2f_track.app.bench import bench_accuracy
    from f2f_track.sim.scenarios import SCENARIOS

    check_outputs([args.json], [*(args.rig or ()), *(args.bvh or ())], args.force)
    rig = _load_rig(args.rig)
    if args.bvh:
        _bench_mocap(args, rig)
        return
    print(f"accuracy bench: rig {rig.size[0]}x{rig.size[1]} px, standoff {args.standoff_m} m, seed {args.seed}; "
          "4% outliers, 2% swaps, 3% dropouts, self-occlusion; frames after the first second")  # fmt: skip
    print("summed setpoint error (px): median, std; rot/pos: median body-frame errors (deg, m)")
    print(f"{'sigma':>5} {'scenario':16} {'method':10} {'avail':>7} {'median':>8} {'std':>10} {'rot':>6} {'pos':>6}"
          f" {'ms med':>7} {'ms p99':>7}")  # fmt: skip
    n = len(args.sigma_px) * len(SCENARIOS)
    bar = _Progress(unit="cells")
    rows = bench_accuracy(rig, args.sigma_px, args.seed, args.standoff_m, args.scheduler, args.workers,
                          progress=lambda d: bar("accuracy", d, n))  # fmt: skip
    bar.end()
    for r in rows:
        for s in r.summaries:
            print(f"{r.sigma_px:5.0f} {r.scenario:16} {s.method:10} {s.availability:7.1%} {s.err_median_px:8.1f} "
                  f"{s.err_std_px:10.1f} {s.rot_median_deg:6.1f} {s.pos_median_m:6.3f} {s.latency_median_ms:7.2f} "
                  f"{s.latency_p99_ms:7.2f}")  # fmt: skip
        t, pf = r.summaries[0], r.summaries[-1]
        print(f"{'':5} {'':16} {'ratios':10} per-frame/tracker median {pf.err_median_px / t.err_median_px:.1f}x, "
              f"std {pf.err_std_px / t.err_std_px:.1f}x; tracker causal/batch median "
              f"{t.err_median_px / r.batch_median_px:.2f} (batch {r.batch_median_px:.1f} px)")  # fmt: skip
    _write_rows_json(args.json, rows)
    if args.causal_bound:
        from f2f_track.app.bench import bench_causal_bound

        print("\ncausal bound: at frames sampled once a second after the first, the causal tracker, each frame")
        print("re-solved in batch from the frames up to it (the best the model allows without later frames),")
        print("and the whole log's batch solution; median summed setpoint error, px")
        print(f"{'sigma':>5} {'scenario':16} {'frames':>6} {'causal':>8} {'bound':>8} {'batch':>8} "
              f"{'causal/bound':>12} {'bound/batch':>11} {'causal/batch':>12}")  # fmt: skip
        for b in bench_causal_bound(rig, args.sigma_px, args.seed, args.standoff_m):
            c, lo, full = b.causal_median_px, b.bound_median_px, b.batch_median_px
            print(f"{b.sigma_px:5.0f} {b.scenario:16} {b.frames:6d} {c:8.1f} {lo:8.1f} {full:8.1f} "
                  f"{c / lo:12.2f} {lo / full:11.2f} {c / full:12.2f}")  # fmt: skip


def _bench_detector(args) -> None:
    if args.labels:
        return _bench_detector_labels(args)
    from f2f_track.app.bench import bench_detector

    rig = _load_rig(args.rig)
    for model in args.model or [None]:
        r = bench_detector(rig, model, args.frames, args.seed)
        print(f"detector bench: {r.model}, input {r.input_size[0]}x{r.input_size[1]}, rig {rig.size[0]}x{rig.size[1]}")
        print(f"  model alone     {r.images_per_s:7.1f} images/s")
        print(f"  detect a pair   median {r.detect_pair_median_ms:6.1f} ms (both views: preprocess, inference, decode)")
        print(f"  end to end      median {r.frame_median_ms:6.1f} ms, p99 {r.frame_p99_ms:6.1f} ms per stereo frame "
              f"(both views + tracker) = {r.frames_per_s:.1f} frames/s over {r.frames} rendered frames")  # fmt: skip


def _bench_detector_labels(args) -> None:
    import json

    from f2f_track.app.bench import bench_detector_labels
    from f2f_track.errors import LogFormatError
    from f2f_track.io.deeplabcut import parse_bodypart_map
    from f2f_track.keypoints import KEYPOINTS

    if args.images and len(args.images) != len(args.labels):
        raise LogFormatError(f"--images: give one folder per --labels file ({len(args.labels)}), or none")
    if args.json is not None:
        check_outputs([args.json], list(args.labels), args.force)
    mapping = None
    if args.bodyparts is not None:  # {bodypart: keypoint(s)} -> {keypoint: (bodypart, ...)}
        mapping = {k: [] for k in KEYPOINTS}
        for part, targets in parse_bodypart_map(args.bodyparts).items():
            for t in (targets,) if isinstance(targets, str) else targets:
                if t not in mapping:
                    raise LogFormatError(f"--bodyparts: {part!r} maps to {t!r}, not one of {KEYPOINTS}")
                mapping[t].append(part)
        mapping = {k: tuple(v) for k, v in mapping.items() if v}
    rows = bench_detector_labels(args.model or [None], args.labels, args.images or None, mapping, args.water,
                                 args.preprocess)  # fmt: skip
    print(f"{'model':34} {'look':10} {'people':>6} {'PCK@0.2':>7} {'clear':>11} {'detected':>8} {'swaps':>9} "
          f"{'apart':>9} {'med err':>7} {'ms/crop':>7}")  # fmt: skip
    for r in rows:
        print(f"{Path(r['model']).name:34} {r['look']:10} {r['people']:6d} {r['pck']:7.3f} "
              f"{r['clear_pck']:6.3f} n={r['clear_people']:<2d} {r['detected_rate']:8.3f} "
              f"{r['swap_rate']:5.3f} /{r['swap_pairs']:<2d} {r['swap_rate_apart']:5.3f} /{r['swap_pairs_apart']:<2d} "
              f"{r['median_error_torso']:7.3f} {r['ms_per_crop']:7.1f}")
    for r in rows:
        print(f"\n{Path(r['model']).name}, {r['look']}: PCK@0.2 per keypoint "
              + ", ".join(f"{k} {v:.2f}" for k, v in r["pck_per_keypoint"].items()))
        print(f"  likelihood    n    PCK  median error / torso (cut-off {r['pcutoff']})")
        for lo, hi, n, pck, med in r["likelihood_table"]:
            print(f"  {lo:4.2f}-{hi:4.2f} {n:4d} {pck:6.2f} {med:8.3f}")
    if args.json is not None:
        atomic_text(args.json, json.dumps(rows, indent=1, default=float))
        print(f"wrote {args.json}")


CAMERA_MOTIONS = ("none", "odometry", "commanded")
SERVO_POSES = ("upright_facing", "upright_away", "inverted_facing", "side_on", "prone_oblique", "prone_facing")
_SERVO_HEADER = (f"{'method':10} {'cam motion':10} {'face 2nd half':>13} {'t face s':>8} {'min m':>6} "
                 f"{'out of view':>11} "
                 f"{'final m':>7} {'final deg':>9} {'twist err m/s':>13} {'rad/s':>6}")  # fmt: skip


def _servo_line(method: str, camera_motion: str, s) -> str:
    return (f"{method:10} {camera_motion:10} {s.face_frac_second_half:13.1%} {s.time_to_face_s:8.1f} "
            f"{s.min_distance_m:6.2f} {s.out_of_view_frames:11d} {s.final_pos_err_m:7.2f} "
            f"{s.final_facing_err_deg:9.1f} "
            f"{s.twist_err_lin_m_per_s:13.3f} {s.twist_err_ang_rad_per_s:6.3f}")  # fmt: skip


def _servo_spec(args, camera_motion: str):
    from f2f_track.sim.detector import DetectorModel
    from f2f_track.sim.servo import ServoSpec

    try:
        return ServoSpec(pose=args.pose, motion=args.motion, distance_m=args.distance_m,
                         bearing_rad=np.radians(args.bearing_deg), duration_s=args.duration_s,
                         standoff_m=args.standoff_m, detector=DetectorModel(sigma_px=args.sigma_px),
                         camera_motion=camera_motion)  # fmt: skip
    except ValueError as exc:
        _usage_error(str(exc))


def _servo(args) -> None:
    import json

    from f2f_track.sim.servo import run_servo, summarize_servo

    if args.out is not None:
        from f2f_track.app.plots import require

        require()
        check_output_folder(args.out, ["servo.json", "trajectory.png", "servo_errors.png", "servo_status.png"],
                            [*(args.rig or ()), args.model], args.force)  # fmt: skip
    rig = _load_rig(args.rig)
    model = None
    if args.images:
        from f2f_track.detect import load_detector

        model = load_detector(args.model)
    runs, bar = {}, _Progress()
    for method in args.servo_methods:
        for cm in args.camera_motion if method == "tracker" else ("none",):
            name = method if method != "tracker" or len(args.camera_motion) == 1 else f"tracker ({cm})"
            runs[name] = run_servo(
                method,
                rig,
                _servo_spec(args, cm),
                seed=args.seed,
                progress=lambda d, n, name=name: bar(name[:10], d, n) if sys.stderr.isatty() else None,
                keypoint_model=model,
            )
    bar.end()
    source = f"rendered images through {args.model.name}" if args.images else f"detector {args.sigma_px} px at 640 px"
    print(f"servo: {args.pose}, diver {args.motion}, start {args.distance_m} m at {args.bearing_deg} deg, "
          f"{args.duration_s:g} s at 15 Hz; {source}; rig {rig.size[0]}x{rig.size[1]}; "
          f"seed {args.seed}; face to face: < 0.3 m and < 20 deg")  # fmt: skip
    print(_SERVO_HEADER)
    summaries = {}
    for name, run in runs.items():
        summaries[name] = summarize_servo(run)
        print(_servo_line(run.method, run.spec.camera_motion, summaries[name]))
    if args.out is not None:
        from f2f_track.app.plots import servo_figures

        args.out.mkdir(parents=True, exist_ok=True)
        atomic_text(args.out / "servo.json", json.dumps({n: vars(s) for n, s in summaries.items()}, indent=1))
        for path in servo_figures(runs, args.out):
            print(f"wrote {path}")


def _number(text: str, what: str, ok) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not ok(value):
        raise argparse.ArgumentTypeError(f"{text!r} is not {what}")
    return value


def _positive(text: str) -> float:
    return _number(text, "a positive finite number", lambda v: math.isfinite(v) and v > 0)


def _finite(text: str) -> float:
    return _number(text, "a finite number", math.isfinite)


def _whole(text: str, smallest: int, what: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if value < smallest:
        raise argparse.ArgumentTypeError(f"{text!r} is not {what}")
    return value


def _count(text: str) -> int:
    return _whole(text, 1, "a positive whole number")


def _seed(text: str) -> int:
    return _whole(text, 0, "a seed (a whole number >= 0)")


class _Parser(argparse.ArgumentParser):
    """argparse with its errors on one line (``f2f-track: error: ...``, exit code 2), as the
    commands' own input errors (exit code 1)."""

    def error(self, message: str):
        print(f"f2f-track: error: {message} (see {self.prog} --help)", file=sys.stderr)
        raise SystemExit(2)


def _usage_error(message: str):
    """One line on stderr and exit code 2, as argparse does for a bad option."""
    print(f"f2f-track: error: {message}", file=sys.stderr)
    raise SystemExit(2)


def _bench_servo(args) -> None:
    import json

    from f2f_track.app.bench import bench_servo
    from f2f_track.sim.servo import ServoSpec

    try:  # every pose and the duration checked before the first of many runs
        for pose in args.poses:
            ServoSpec(pose=pose, duration_s=args.duration_s)
    except ValueError as exc:
        _usage_error(str(exc))
    check_outputs([args.json], [p for paths in args.rig or () for p in paths], args.force)

    rigs = {}
    for paths in args.rig or [[Path(_default_rig())]]:
        rigs[Path(paths[0]).stem] = load_rig(*paths)
    methods = ("perfect", "tracker", "kalman", "per-frame")
    n_total = len(rigs) * len(args.poses) * len(args.motions) * len(args.sigma_px) * (3 + len(args.camera_motion))
    bar = _Progress()
    rows = bench_servo(
        rigs,
        args.poses,
        args.sigma_px,
        args.motions,
        methods,
        args.camera_motion,
        args.seed,
        args.duration_s,
        progress=lambda d: bar("servo", d, n_total) if sys.stderr.isatty() else None,
        scheduler=args.scheduler,
        workers=args.workers,
    )
    bar.end()
    print(f"servo bench: start 3.5 m at 35 deg, {args.duration_s:g} s at 15 Hz, seed {args.seed}; 4% outliers, "
          "2% swaps, 3% dropouts, self-occlusion; face to face: < 0.3 m and < 20 deg")  # fmt: skip
    print(f"{'rig':40} {'pose':16} {'motion':8} {'sigma':>5} " + _SERVO_HEADER)
    for r in rows:
        print(f"{r.rig:40} {r.pose:16} {r.motion:8} {r.sigma_px:5.0f} " + _servo_line(r.summary.method, r.camera_motion,
                                                                                      r.summary))  # fmt: skip
    print("\nagainst the perfect-perception run of the same rig, pose, motion and noise: converged (face to face")
    print(">= 90 % of the second half) where it converged; face-to-face fraction within 10 % of its; frames out of")
    print("view beyond its own + 2 % of the frames; the closest approach")
    from f2f_track.app.bench import servo_verdicts

    for v in servo_verdicts(rows, [("tracker", c) for c in args.camera_motion] + [("kalman", "none"),
                                                                                  ("per-frame", "none")]):  # fmt: skip
        print(f"  {v['method']:10} camera motion {v['camera_motion']:9}: converged {v['converged']} of "
              f"{v['reference_converged']}, within 10 % {v['within_10pct']} of {v['runs']}, more out of view "
              f"{v['more_out_of_view']}, closest {v['min_distance_m']:.2f} m")  # fmt: skip
    if args.json is not None:
        atomic_text(
            args.json,
            json.dumps(
                [
                    {
                        "rig": r.rig,
                        "pose": r.pose,
                        "motion": r.motion,
                        "sigma_px": r.sigma_px,
                        "camera_motion": r.camera_motion,
                        **vars(r.summary),
                    }
                    for r in rows
                ],
                indent=1,
            )
        )
        print(f"wrote {args.json}")


def _default_rig():
    from f2f_track.io.calib import DEFAULT_RIG

    return DEFAULT_RIG


def _poses() -> tuple[str, ...]:
    from f2f_track.sim.poses import CANONICAL_POSES

    return tuple(CANONICAL_POSES)


def _add_force(parser) -> None:
    parser.add_argument("--force", action="store_true", help="replace outputs that exist (else they are refused)")


def _parser_servo(sub) -> None:
    from f2f_track.sim.servo import DIVER_MOTIONS, SERVO_METHODS

    sv = sub.add_parser("servo", help="close the loop: a simulated robot driven by each method's IBVS twist")
    _add_rig(sv)
    _add_force(sv)
    sv.add_argument("--pose", default="upright_facing", choices=_poses(),
                    help="the diver's canonical pose (f2f_track.sim.poses)")  # fmt: skip
    sv.add_argument("--motion", default="hover", choices=tuple(DIVER_MOTIONS), help="the diver's own motion")
    sv.add_argument("--methods", nargs="+", dest="servo_methods", default=list(SERVO_METHODS),
                    choices=SERVO_METHODS, help="controller sources, side by side")  # fmt: skip
    sv.add_argument("--camera-motion", nargs="+", default=["none", "odometry"], choices=CAMERA_MOTIONS,
                    help="what the tracker is told of the camera's motion (one run each)")  # fmt: skip
    sv.add_argument("--sigma-px", type=_positive, default=10.0, help="detector noise per axis, pixels at 640 px width")
    sv.add_argument("--distance-m", type=_positive, default=3.5, help="start distance to the diver, metres")
    sv.add_argument("--bearing-deg", type=_finite, default=35.0, help="start bearing off the diver's facing, degrees")
    sv.add_argument("--duration-s", type=_positive, default=40.0, help="length of the run, seconds")
    sv.add_argument("--standoff-m", type=_positive, default=2.0, help="desired standoff distance, metres")
    sv.add_argument("--seed", type=_seed, default=1, help="random seed (diver, articulation, detector noise)")
    sv.add_argument("--out", type=Path, default=None, help="folder for servo.json and the figures")
    sv.add_argument("--images", action="store_true",
                    help="render both views every frame and detect with --model instead of the error model")
    sv.add_argument("--model", type=Path, default=RENDER_MODEL,
                    help="with --images: the keypoint model (default: the render-trained one)")  # fmt: skip
    sv.set_defaults(func=_servo)


def _parser_bench_servo(sub) -> None:
    from f2f_track.sim.servo import DIVER_MOTIONS

    bs = sub.add_parser("servo", help="the closed-loop grid: poses x noise x rigs, every method")
    bs.add_argument(
        "--rig",
        type=Path,
        nargs="+",
        action="append",
        metavar="FILE",
        help="a calibration file or a ROS camera_info pair; repeat for more rigs (default: the paper rig)",
    )
    bs.add_argument("--poses", nargs="+", default=list(SERVO_POSES), choices=_poses(), help="canonical diver poses")
    bs.add_argument("--motions", nargs="+", default=["hover"], choices=tuple(DIVER_MOTIONS), help="diver motions")
    bs.add_argument("--sigma-px", type=_positive, nargs="+", default=[2.0, 10.0],
                    help="detector noise levels, px at 640 px width")  # fmt: skip
    bs.add_argument("--camera-motion", nargs="+", default=["none", "odometry"], choices=CAMERA_MOTIONS,
                    help="what the tracker is told of the camera's motion")  # fmt: skip
    bs.add_argument("--duration-s", type=_positive, default=40.0, help="length of each run, seconds")
    bs.add_argument("--seed", type=_seed, default=1, help="random seed")
    bs.add_argument("--json", type=Path, default=None, help="write the rows as JSON here")
    _add_force(bs)
    _add_parallel(bs)
    bs.set_defaults(func=_bench_servo)


def _add_rig(parser: argparse.ArgumentParser, default: str = "calib/paper_640x480.yaml") -> None:
    parser.add_argument("--rig", type=Path, nargs="+", action=_RigPaths, metavar="FILE",
                        help=f"calibration file (OpenCV, Kalibr, ORB-SLAM, a DSO folder), or the left and right "
                             f"camera_info of a ROS pair (default: {default})")  # fmt: skip


class _RigPaths(argparse.Action):
    """``--rig FILE [RIGHT]``: one or two paths."""

    def __call__(self, parser, namespace, values, option_string=None):
        if len(values) > 2:
            parser.error(f"{option_string} takes one calibration file or a ROS pair (two), got {len(values)}")
        setattr(namespace, self.dest, values)


def _add_replay_options(parser: argparse.ArgumentParser) -> None:
    from f2f_track.baselines.methods import METHODS

    parser.add_argument("--method", dest="methods", choices=(*METHODS, "all"), default="all",
                        help="which method to run (default: all, side by side)")  # fmt: skip
    parser.add_argument("--standoff-m", type=_positive, default=2.0, help="desired standoff distance, metres")
    parser.add_argument("--sigma-px", type=_positive, default=10.0, help="detector noise the estimators assume, pixels")


def _add_dlc_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--bodyparts", help="bodypart map: 'part=keypoint,...' or a YAML file of part: keypoint")
    parser.add_argument("--rate-hz", type=_positive, help="frame rate of the videos, Hz (or --timestamps)")
    parser.add_argument("--timestamps", type=Path, help="file of one timestamp (s) per frame")
    parser.add_argument("--individual", help="the individual to import from multi-animal DeepLabCut files")


def _parser_demo(sub) -> None:
    from f2f_track.sim.scenarios import SCENARIOS

    demo = sub.add_parser("demo", help="replay the shipped logs: the side-by-side table and the plots")
    demo.add_argument("--out", type=Path, default=Path("demo_out"), help="folder for the plots and metrics")
    _add_force(demo)
    demo.add_argument("--images", action="store_true", help="render a stereo dive, detect keypoints, track")
    demo.add_argument("--model", type=Path, default=RENDER_MODEL,
                      help="with --images: the keypoint model (default: the render-trained one)")  # fmt: skip
    demo.add_argument("--duration-s", type=_positive, default=10.0, help="with --images: length of the dive, seconds")
    demo.add_argument("--seed", type=_seed, default=0, help="with --images: random seed")
    demo.add_argument("--scenario", default="side_on", choices=tuple(SCENARIOS), help="with --images: the dive")
    _add_replay_options(demo)
    demo.set_defaults(func=_demo)


def _parser_replay(sub) -> None:
    rp = sub.add_parser("replay", help="run the methods side by side on a logged dive and score them")
    rp.add_argument("log", type=Path, nargs="?",
                    help="an f2f_track log (.jsonl), or many: a folder of them or a glob pattern (quoted), "
                         "replayed in parallel; or use --dlc")  # fmt: skip
    _add_rig(rp)
    rp.add_argument("--dlc", type=Path, nargs=2, metavar=("LEFT", "RIGHT"),
                    help="DeepLabCut outputs (.csv or .h5) of the left and the right camera")  # fmt: skip
    _add_dlc_options(rp)
    rp.add_argument("--reference", type=Path, help="hand-labelled setpoint: six lines 'u_px v_px' (no ground truth)")
    rp.add_argument("--out", type=Path, help="folder for metrics.json, TUM trajectories and PNG plots")
    rp.add_argument("--no-plots", action="store_true", help="with --out: metrics and trajectories only")
    _add_force(rp)
    _add_replay_options(rp)
    _add_parallel(rp)
    rp.set_defaults(func=_replay)


def _parser_import_dlc(sub) -> None:
    im = sub.add_parser("import-dlc", help="convert a DeepLabCut CSV/H5 pair into an f2f_track log")
    im.add_argument("left", type=Path, help="left camera's DeepLabCut output (.csv or .h5)")
    im.add_argument("right", type=Path, help="right camera's DeepLabCut output (.csv or .h5)")
    im.add_argument("--out", type=Path, required=True, help="log to write (.jsonl)")
    _add_force(im)
    _add_rig(im, default="none: the log carries no rig, and replay then needs --rig")
    _add_dlc_options(im)
    im.set_defaults(func=_import_dlc)


def _parser_simulate(sub) -> None:
    sim = sub.add_parser("simulate", help="write scenario logs with ground truth")
    sim.add_argument("scenarios", nargs="*", help="scenario names (default: all)")
    sim.add_argument("--out", type=Path, required=True, help="folder; one <scenario>.jsonl each")
    _add_force(sim)
    _add_rig(sim)
    sim.add_argument("--sigma-px", type=_positive, default=10.0, help="detector noise per axis, pixels at 640 px width")
    sim.add_argument("--duration-s", type=_positive, help="length, seconds (default: the scenario's)")
    sim.add_argument("--rate-hz", type=_positive, default=15.0, help="frame rate, Hz")
    sim.add_argument("--seed", type=_seed, default=0, help="random seed")
    sim.add_argument("--bvh", type=Path, help="a motion-capture take (BVH) as the diver instead of the scenarios")
    sim.add_argument("--pose", nargs="+", default=["upright_facing"], choices=_poses(),
                     help="with --bvh: the diver pose(s)")  # fmt: skip
    sim.add_argument("--distance-m", type=_positive, default=2.5, help="with --bvh: distance to the diver, metres")
    sim.set_defaults(func=_simulate)


def _parser_table1(sub) -> None:
    t1 = sub.add_parser("table1", help="the paper's Table I protocol: per-frame vs tracker")
    _add_rig(t1)
    t1.add_argument("--sigma-px", type=_positive, default=10.0, help="detector noise per axis, pixels at 640 px width")
    t1.add_argument("--frames", type=_count, default=50, help="frames per pose and distance")
    t1.add_argument("--standoff-m", type=_positive, default=2.0, help="desired standoff distance, metres")
    t1.add_argument("--seed", type=_seed, default=0, help="random seed")
    t1.set_defaults(func=_table1)


def _parser_track(sub) -> None:
    tr = sub.add_parser("track", help="detect keypoints in stereo images, track, write a log (and overlays)")
    tr.add_argument("--left", type=Path, help="left image folder or video")
    tr.add_argument("--right", type=Path, help="right image folder or video")
    tr.add_argument("--bag", type=Path, help="a ROS 1 .bag or a rosbag2 folder (sqlite3 or MCAP)")
    tr.add_argument("--left-topic", help="left image topic in --bag")
    tr.add_argument("--right-topic", help="right image topic in --bag")
    tr.add_argument("--info-topics", nargs=2, metavar=("LEFT", "RIGHT"),
                    help="with --bag: the camera_info topics the rig is read from when --rig is not given "
                         "(default: camera_info beside each image topic)")  # fmt: skip
    tr.add_argument("--out-bag", type=Path,
                    help="with --bag: write the results as a rosbag2 (MCAP) folder of standard messages (diver "
                         "pose with covariance, camera and vehicle twist, tf, markers, diagnostics)")  # fmt: skip
    tr.add_argument("--cam2vehicle", type=_finite, nargs=16, metavar="M",
                    help="with --out-bag: the camera-to-vehicle transform, 16 numbers row-major "
                         "(default: identity)")  # fmt: skip
    _add_rig(tr, default="calib/paper_640x480.yaml; with --bag, the bag's camera_info")
    tr.add_argument("--model", type=Path, default=DEFAULT_MODEL,
                    help="keypoint model: an .onnx with its card beside it, or a .card.yaml (default: MoveNet "
                         "Thunder, for real images)")  # fmt: skip
    tr.add_argument("--out", type=Path, default=Path("track_out"), help="folder for log.jsonl and overlays")
    _add_force(tr)
    tr.add_argument("--overlays", action="store_true", help="write overlay PNGs of keypoints, setpoint, status")
    tr.add_argument("--overlay-video", type=Path, help="write the overlays as a Motion-JPEG .avi too")
    tr.add_argument("--rate-hz", type=_positive, default=15.0, help="frame rate of image folders, Hz")
    tr.add_argument("--standoff-m", type=_positive, default=2.0, help="desired standoff distance, metres")
    tr.add_argument("--sigma-px", type=_positive, default=10.0, help="detector noise the tracker assumes, pixels")
    tr.set_defaults(func=_track)


def _parser_bench_tracker(sub) -> None:
    bt = sub.add_parser("tracker", help="update() latency vs a bare GTSAM graph, memory, batch speed")
    _add_rig(bt)
    bt.add_argument("--duration-s", type=_positive, default=3600.0, help="length of the generated log, seconds")
    bt.add_argument("--rate-hz", type=_positive, default=15.0, help="frame rate, Hz")
    bt.add_argument("--sigma-px", type=_positive, default=10.0, help="detector noise per axis, pixels at 640 px width")
    bt.add_argument("--batch-s", type=_positive, default=60.0, help="length of the log smoothed in batch, seconds")
    bt.add_argument("--no-covariance", action="store_true", help="do not compute the pose covariance per update")
    bt.add_argument("--camera-motion", action="store_true",
                    help="give the tracker the hovering robot's motion every frame (camera_motion)")  # fmt: skip
    bt.set_defaults(func=_bench)


def _parser_bench_detector(sub) -> None:
    bd = sub.add_parser("detector", help="keypoint model speed end to end; with --labels, accuracy on labelled images")
    _add_rig(bd)
    bd.add_argument("--model", type=Path, nargs="+", default=None,
                    help="models (an .onnx with its card beside it, or a .card.yaml), side by side; default: the "
                         "default model for real images")  # fmt: skip
    bd.add_argument("--frames", type=_count, default=90, help="rendered stereo frames to time end to end")
    bd.add_argument("--seed", type=_seed, default=0, help="random seed")
    bd.add_argument("--labels", type=Path, nargs="+", default=None,
                    help="labelled people to score the models on: COCO keypoint JSON, or DeepLabCut "
                         "CollectedData_*.csv (single- or multi-animal)")  # fmt: skip
    bd.add_argument("--images", type=Path, nargs="+", default=None,
                    help="with --labels: the image folder of each file (default: beside it)")  # fmt: skip
    bd.add_argument("--bodyparts", default=None,
                    help="with --labels: YAML/JSON map {label name: keypoint or [keypoints]} (default: eyes -> "
                         "nose_bridge, shoulders -> neck, shoulders and hips by name)")  # fmt: skip
    bd.add_argument("--water", nargs="+", default=["clear"], choices=("clear", "water_3m", "turbid_3m", "dark"),
                    help="with --labels: also through these underwater looks")  # fmt: skip
    bd.add_argument("--preprocess", default="none", choices=("none", "gray_world", "clahe", "gray_world+clahe"),
                    help="with --labels: image preprocessing before the detector")  # fmt: skip
    bd.add_argument("--json", type=Path, default=None, help="with --labels: write the rows as JSON")
    bd.add_argument("--force", action="store_true", help="replace an existing --json file")
    bd.set_defaults(func=_bench_detector)


def _parser_bench_accuracy(sub) -> None:
    ba = sub.add_parser("accuracy", help="every method on every scenario against ground truth")
    _add_rig(ba)
    ba.add_argument(
        "--sigma-px",
        type=_positive,
        nargs="+",
        default=[2.0, 10.0],
        help="detector noise levels, pixels at 640 px width (the estimators are told them in the rig's pixels)",
    )
    ba.add_argument("--seed", type=_seed, default=1, help="scenario seed")
    ba.add_argument("--bvh", type=Path, nargs="+", help="motion-capture takes (BVH): run these in --poses instead")
    ba.add_argument("--poses", nargs="+", choices=_poses(), help="with --bvh: the diver poses",
                    default=["upright_facing", "upright_away", "inverted_facing", "side_on", "prone_facing"])
    ba.add_argument("--duration-s", type=_positive, default=30.0, help="with --bvh: seconds per run")
    ba.add_argument("--standoff-m", type=_positive, default=2.0, help="desired standoff distance, metres")
    ba.add_argument(
        "--causal-bound",
        action="store_true",
        help="also re-solve sampled frames from the frames up to them: how close a causal estimate can get",
    )
    ba.add_argument("--json", type=Path, default=None,
                    help="write the rows as JSON here: 'rows' (the same for serial and parallel runs) and 'timing'")
    _add_force(ba)
    _add_parallel(ba)
    ba.set_defaults(func=_bench_accuracy)


def build_parser() -> argparse.ArgumentParser:
    ap = _Parser(prog="f2f-track", description="Face-to-face diver tracking for underwater robots.")
    ap.add_argument("-v", "--verbose", action="store_true", help="log at DEBUG level")
    from f2f_track import __version__

    ap.add_argument("--version", action="version", version=f"f2f-track {__version__}")
    sub = ap.add_subparsers(dest="command", required=True)
    _parser_demo(sub)
    _parser_replay(sub)
    _parser_import_dlc(sub)
    _parser_simulate(sub)
    _parser_table1(sub)
    _parser_track(sub)
    _parser_servo(sub)
    bench = sub.add_parser("bench", help="benchmarks that print figures")
    bench_sub = bench.add_subparsers(dest="target", required=True)
    _parser_bench_tracker(bench_sub)
    _parser_bench_detector(bench_sub)
    _parser_bench_accuracy(bench_sub)
    _parser_bench_servo(bench_sub)
    return ap


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    logging.basicConfig(
        level=logging.DEBUG if args.verbose else logging.WARNING, format="%(levelname)s %(name)s: %(message)s"
    )
    if getattr(args, "methods", None) is not None:
        from f2f_track.baselines.methods import METHODS

        args.methods = METHODS if args.methods == "all" else (args.methods,)
    try:
        args.func(args)
    except F2FError as exc:
        print(f"f2f-track: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:  # every output is written whole or not at all (f2f_track.io.outputs)
        print("f2f-track: interrupted; no output left half-written", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
