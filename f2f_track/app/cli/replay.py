"""``f2f-track replay``: the methods side by side on a logged dive (or many), scored against its
truth or its reference, or described by what the runs show."""

from __future__ import annotations

import json
import logging
from pathlib import Path

import numpy as np

from f2f_track.app.cli.common import add_force, add_parallel, add_rig, positive, resolve_rig
from f2f_track.app.cli.tables import Column, Table, print_table
from f2f_track.app.progress import Progress
from f2f_track.errors import LogFormatError
from f2f_track.io.outputs import atomic_text, check_output_folder

__all__ = ["add_parser", "run", "replay_table", "unlabelled_table", "many_table", "replay_one", "check_replay_outputs",
           "add_replay_options"]  # fmt: skip


def add_replay_options(parser) -> None:
    from f2f_track.baselines.methods import METHODS

    parser.add_argument("--method", dest="methods", choices=(*METHODS, "all"), default="all",
                        help="which method to run (default: all, side by side)")  # fmt: skip
    parser.add_argument("--standoff-m", type=positive, default=2.0, help="desired standoff distance, metres")
    parser.add_argument("--sigma-px", type=positive, default=10.0, help="detector noise the estimators assume, pixels")


def add_dlc_options(parser) -> None:
    parser.add_argument("--bodyparts", help="bodypart map: 'part=keypoint,...' or a YAML file of part: keypoint")
    parser.add_argument("--rate-hz", type=positive, help="frame rate of the videos, Hz (or --timestamps)")
    parser.add_argument("--timestamps", type=Path, help="file of one timestamp (s) per frame")
    parser.add_argument("--individual", help="the individual to import from multi-animal DeepLabCut files")


def add_parser(sub) -> None:
    rp = sub.add_parser("replay", help="run the methods side by side on a logged dive and score them")
    rp.add_argument("log", type=Path, nargs="?",
                    help="an f2f_track log (.jsonl), or many: a folder of them or a glob pattern (quoted), "
                         "replayed in parallel; or use --dlc")  # fmt: skip
    add_rig(rp)
    rp.add_argument("--dlc", type=Path, nargs=2, metavar=("LEFT", "RIGHT"),
                    help="DeepLabCut outputs (.csv or .h5) of the left and the right camera")  # fmt: skip
    add_dlc_options(rp)
    rp.add_argument("--reference", type=Path, help="hand-labelled setpoint: six lines 'u_px v_px' (no ground truth)")
    rp.add_argument("--out", type=Path, help="folder for metrics.json, TUM trajectories and PNG plots")
    rp.add_argument("--no-plots", action="store_true", help="with --out: metrics and trajectories only")
    add_force(rp)
    add_replay_options(rp)
    add_parallel(rp)
    rp.set_defaults(func=run)


def unlabelled_table(report) -> Table:
    """A log without truth or reference: what each method's run shows."""
    table = Table((Column("method", "15"), Column("avail", "7.1%"), Column("jitter med", "10.1f"),
                   Column("p95", "7.1f"), Column("|v| m/s med", "11.3f"), Column("p95", "6.3f"),
                   Column("|w| rad/s med", "13.3f"), Column("p95", "6.3f"), Column("ms med", "7.2f"),
                   Column("ms p99", "7.2f"), Column("seconds per status", "", gap="  ")), [
        f"replay: {report.source}: {report.frames} frames, {report.duration_s:.1f} s; standoff {report.standoff_m} m; "
        f"no ground truth and no reference: what the runs show, frames after {report.settle_s:g} s",
        "jitter: summed setpoint change between consecutive frames, px; twist: plain IBVS law, gain 0.5"])  # fmt: skip
    for name, u in report.unlabelled.items():
        per = ", ".join(f"{k} {v:.1f}" for k, v in sorted(u.seconds_per_status.items()))
        table.add(name, u.availability, u.jitter_px_median, u.jitter_px_p95, u.speed_m_per_s_median,
                  u.speed_m_per_s_p95, u.rate_rad_per_s_median, u.rate_rad_per_s_p95, u.latency_ms_median,
                  u.latency_ms_p99, per)  # fmt: skip
    return table


def replay_table(report) -> Table:
    """A scored log: each method's summary against the truth or the reference."""
    table = Table((Column("method", "15"), Column("avail", "7.1%"), Column("mean +- std", "{:10.1f} +- {:9.1f}",
                                                                           head=">22"),
                   Column("median", "8.1f"), Column("rot deg", "7.1f"), Column("pos m", "6.3f"),
                   Column("ms med", "7.2f"), Column("ms p99", "7.2f"), Column("frames/s", "9.0f"),
                   Column("rejected", "8d")), [
        f"replay: {report.source}: {report.frames} frames, {report.duration_s:.1f} s; standoff {report.standoff_m} m; "
        f"scored against the {report.against}, frames after {report.settle_s:g} s",
        "summed setpoint error (the paper's metric), px; rot/pos: median body-frame error (deg, m)"])  # fmt: skip
    for s in report.summaries.values():
        table.add(s.method, s.availability, (s.err_mean_px, s.err_std_px), s.err_median_px, s.rot_median_deg,
                  s.pos_median_m, s.latency_median_ms, s.latency_p99_ms, s.frames_per_s, s.rejected)  # fmt: skip
    return table


def _ratios(report) -> list[str]:
    lines = []
    if "tracker" in report.summaries and "per-frame" in report.summaries:
        t, pf = report.summaries["tracker"], report.summaries["per-frame"]
        line = (f"per-frame / tracker: median {pf.err_median_px / t.err_median_px:.1f}x, "
                f"std {pf.err_std_px / t.err_std_px:.1f}x")  # fmt: skip
        if "tracker (batch)" in report.summaries:
            b = report.summaries["tracker (batch)"]
            line += f"; tracker causal / batch: median {t.err_median_px / b.err_median_px:.2f}"
        lines.append(line)
    if np.isfinite(report.floor_median_px) and "tracker" in report.summaries:
        t = report.summaries["tracker"]
        lines.append(f"rigid floor (the setpoint of the log's mean body-frame shape against each frame's): median "
                     f"{report.floor_median_px:.1f} px; tracker / floor {t.err_median_px / report.floor_median_px:.2f}")
    return lines


def print_report(report) -> None:
    if not report.scored:
        print_table(unlabelled_table(report))
    else:
        print_table(replay_table(report), _ratios(report))


def replay_one(log, rig, args, out_dir) -> None:
    """Replay one log with the command's options; print the table; write ``out_dir``."""
    from f2f_track.app.replay import read_reference, replay, write_outputs

    reference = read_reference(args.reference) if getattr(args, "reference", None) else None
    bar = Progress(min_total=1000)
    report = replay(log, rig, args.methods, args.standoff_m, args.sigma_px, reference, progress=bar)
    bar.end()
    print_report(report)
    if out_dir is not None:
        written = write_outputs(report, log, rig, out_dir, plots=not getattr(args, "no_plots", False))
        print(f"wrote {', '.join(p.name for p in written)} to {out_dir}")


def check_replay_outputs(args, out_dir, inputs) -> None:
    from f2f_track.app.replay import output_names

    if out_dir is not None and not getattr(args, "no_plots", False):
        from f2f_track.app.plots import require

        require()
    if out_dir is not None:
        check_output_folder(out_dir, output_names(args.methods, not getattr(args, "no_plots", False)), inputs,
                            args.force)  # fmt: skip


def many_table(reports) -> Table:
    """Many logs: each method's figures on each."""
    table = Table((Column("log", "28"), Column("method", "15"), Column("frames", "6d"), Column("avail", "7.1%"),
                   Column("median", "8.1f"), Column("mean", "8.1f"), Column("rot deg", "7.1f"),
                   Column("pos m", "6.3f"), Column("ms med", "7.2f")),
                  [f"replay: {len(reports)} logs; summed setpoint error (px) against each log's truth, frames after "
                   f"{reports[0].settle_s:g} s; unlabelled logs: jitter (px) instead"])  # fmt: skip
    for r in reports:
        name = Path(r.source).stem[:28]
        for m, s in r.summaries.items():
            med, mean = s.err_median_px, s.err_mean_px
            if not r.scored and r.unlabelled and m in r.unlabelled:
                med, mean = r.unlabelled[m].jitter_px_median, float("nan")
            table.add(name, m, r.frames, s.availability, med, mean, s.rot_median_deg, s.pos_median_m,
                      s.latency_median_ms)  # fmt: skip
    return table


def _replay_many(args) -> None:
    """``replay DIR_OR_GLOB``: every log, on Dask (app.parallel), one merged table and JSON."""
    from f2f_track.app.parallel import run_tasks
    from f2f_track.app.replay import log_paths, merged_json, output_names, replay_file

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
    bar = Progress(min_total=1, unit="logs")
    reports = run_tasks(replay_file, tasks, [str(p) for p in paths], args.scheduler, args.workers,
                        progress=lambda done: bar("replayed", done, len(paths)))  # fmt: skip
    bar.end()
    print_table(many_table(reports))
    if args.out is not None:
        atomic_text(args.out / "replay.json", json.dumps(merged_json(reports), indent=1))
        print(f"wrote replay.json and one folder per log ({len(paths)}) to {args.out}")


def run(args) -> None:
    from f2f_track.io.deeplabcut import import_dlc_pair
    from f2f_track.io.log import read_log

    if (args.log is None) == (args.dlc is None):
        raise LogFormatError("give a LOG or --dlc LEFT RIGHT, not both")
    if args.log is not None and (args.log.is_dir() or any(c in str(args.log) for c in "*?[")):
        return _replay_many(args)
    check_replay_outputs(args, args.out, [args.log, *(args.dlc or ()), args.reference, args.timestamps])
    if args.log is not None:
        log = read_log(args.log)
    else:
        log = import_dlc_pair(*args.dlc, bodyparts=args.bodyparts, rate_hz=args.rate_hz, timestamps=args.timestamps,
                              individual=args.individual)  # fmt: skip
    if args.rig is None and log.rig is None:
        raise LogFormatError(f"{log.source}: the log carries no rig; give --rig")
    rig = resolve_rig(args.rig) if args.rig is not None else log.rig
    if log.rig is not None and args.rig is not None and log.rig.size != rig.size:
        logging.getLogger(__name__).warning("--rig image size %s differs from the log's %s", rig.size, log.rig.size)
    replay_one(log, rig, args, args.out)
