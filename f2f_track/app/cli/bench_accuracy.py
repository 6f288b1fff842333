"""``f2f-track bench accuracy``: every method on every scenario against the ground truth (with
``--causal-bound``, how close a causal estimate can get); with ``--bvh``, motion-capture takes as
the diver."""

from __future__ import annotations

from pathlib import Path

from f2f_track.app.cli.common import (
    add_force,
    add_parallel,
    add_rig,
    poses,
    positive,
    resolve_rig,
    seed,
    write_rows_json,
)
from f2f_track.app.cli.tables import Column, Table, print_table
from f2f_track.app.progress import Progress
from f2f_track.io.outputs import check_outputs

__all__ = ["add_parser", "run", "accuracy_table", "causal_bound_table", "mocap_table", "mocap_verdict_lines"]

_NOISE_MODEL = "4% outliers, 2% swaps, 3% dropouts, self-occlusion"


def add_parser(sub) -> None:
    ba = sub.add_parser("accuracy", help="every method on every scenario against ground truth")
    add_rig(ba)
    ba.add_argument("--sigma-px", type=positive, nargs="+", default=[2.0, 10.0],
                    help="detector noise levels, pixels at 640 px width (the estimators are told them in the rig's "
                         "pixels)")  # fmt: skip
    ba.add_argument("--seed", type=seed, default=1, help="scenario seed")
    ba.add_argument("--bvh", type=Path, nargs="+", help="motion-capture takes (BVH): run these in --poses instead")
    ba.add_argument("--poses", nargs="+", choices=poses(), help="with --bvh: the diver poses",
                    default=["upright_facing", "upright_away", "inverted_facing", "side_on", "prone_facing"])
    ba.add_argument("--duration-s", type=positive, default=30.0, help="with --bvh: seconds per run")
    ba.add_argument("--standoff-m", type=positive, default=2.0, help="desired standoff distance, metres")
    ba.add_argument("--causal-bound", action="store_true",
                    help="also re-solve sampled frames from the frames up to them: how close a causal estimate can "
                         "get")  # fmt: skip
    ba.add_argument("--json", type=Path, default=None,
                    help="write the rows as JSON here: 'rows' (the same for serial and parallel runs) and 'timing'")
    add_force(ba)
    add_parallel(ba)
    ba.set_defaults(func=run)


def accuracy_table(rows, rig, args) -> Table:
    """Each scenario and noise level: every method's summary, then the ratios."""
    table = Table((Column("sigma", "5.0f"), Column("scenario", "16"), Column("method", "10"), Column("avail", "7.1%"),
                   Column("median", "8.1f"), Column("std", "10.1f"), Column("rot", "6.1f"), Column("pos", "6.3f"),
                   Column("ms med", "7.2f"), Column("ms p99", "7.2f")), [
        f"accuracy bench: rig {rig.size[0]}x{rig.size[1]} px, standoff {args.standoff_m} m, seed {args.seed}; "
        f"{_NOISE_MODEL}; frames after the first second",
        "summed setpoint error (px): median, std; rot/pos: median body-frame errors (deg, m)"])  # fmt: skip
    for r in rows:
        for s in r.summaries:
            table.add(r.sigma_px, r.scenario, s.method, s.availability, s.err_median_px, s.err_std_px,
                      s.rot_median_deg, s.pos_median_m, s.latency_median_ms, s.latency_p99_ms)  # fmt: skip
        t, pf = r.summaries[0], r.summaries[-1]
        table.note(f"{'':5} {'':16} {'ratios':10} per-frame/tracker median {pf.err_median_px / t.err_median_px:.1f}x, "
                   f"std {pf.err_std_px / t.err_std_px:.1f}x; tracker causal/batch median "
                   f"{t.err_median_px / r.batch_median_px:.2f} (batch {r.batch_median_px:.1f} px)")  # fmt: skip
    return table


def causal_bound_table(bounds) -> Table:
    table = Table((Column("sigma", "5.0f"), Column("scenario", "16"), Column("frames", "6d"), Column("causal", "8.1f"),
                   Column("bound", "8.1f"), Column("batch", "8.1f"), Column("causal/bound", "12.2f"),
                   Column("bound/batch", "11.2f"), Column("causal/batch", "12.2f")), [
        "\ncausal bound: at frames sampled once a second after the first, the causal tracker, each frame",
        "re-solved in batch from the frames up to it (the best the model allows without later frames),",
        "and the whole log's batch solution; median summed setpoint error, px"])  # fmt: skip
    for b in bounds:
        c, lo, full = b.causal_median_px, b.bound_median_px, b.batch_median_px
        table.add(b.sigma_px, b.scenario, b.frames, c, lo, full, c / lo, lo / full, c / full)
    return table


def mocap_table(rows, rig, args) -> Table:
    """Each take, pose and noise level: the tracker against the floor and the data, the
    baselines, availability and the learned shape."""
    table = Table((Column("take", "34"), Column("pose", "16"), Column("sigma", "5.0f"), Column("tracker", "8.1f"),
                   Column("floor", "7.1f"), Column("trk/floor", "9.2f"), Column("data", "7.1f"),
                   Column("trk/bound", "9.2f"), Column("per-frame", "10.1f"), Column("pf/trk", "7.1f"),
                   Column("kalman", "8.1f"), Column("avail", "7.1%"), Column("shoulders", "+9.1%"),
                   Column("hips", "+6.1%"), Column("torso", "+6.1%"), Column("head", "+6.1%")), [
        f"accuracy bench on motion capture: rig {rig.size[0]}x{rig.size[1]} px, standoff {args.standoff_m} m, "
        f"seed {args.seed}, {args.duration_s:g} s per run; {_NOISE_MODEL}",
        "summed setpoint error (px) against the instantaneous truth, median after the first second; floor: the",
        "take's rigid floor (its mean body-frame shape); shape: the tracker's learned shoulder / hip width, torso",
        "length and neck-to-nose-bridge distance against the take's mean, relative error; data: what the data alone",
        "allow (a prior-free shape with the true body frame known), trk/bound: the tracker against max(floor, data)",
    ])  # fmt: skip
    for r in rows:
        t, k, pf = r.summaries
        e = r.shape_rel_err
        bound = max(r.floor_median_px, r.data_bound_median_px)
        table.add(r.take, r.pose, r.sigma_px, t.err_median_px, r.floor_median_px, t.err_median_px / r.floor_median_px,
                  r.data_bound_median_px, t.err_median_px / bound, pf.err_median_px,
                  pf.err_median_px / t.err_median_px, k.err_median_px, t.availability, e["shoulder_width"],
                  e["hip_width"], e["torso_length"], e["neck_to_nose_bridge"])  # fmt: skip
    return table


def mocap_verdict_lines(verdicts) -> list[str]:
    """The counts of :func:`~f2f_track.app.bench.mocap_verdicts`, a line per noise level."""
    return [f"{v['sigma_px']:g} px: tracker within {v['factor']}x of the floor in {v['within_floor']} of "
            f"{v['runs']} (median ratio {v['median_trk_over_floor']:.2f}); the data alone in "
            f"{v['data_within_floor']}; the tracker within {v['factor']}x of max(floor, data) in "
            f"{v['within_bound']}; per-frame >= 10x the tracker in {v['per_frame_10x']} (median ratio "
            f"{v['median_per_frame_over_trk']:.1f}); shoulders, hips and "
            f"torso within {v['shape_tol']:.0%} in {v['shape_within']} (the median over the run in "
            f"{v['shape_median_within']}; the data alone in {v['data_shape_within']}; the median where the data "
            f"are in {v['shape_median_within_shown']}); available >= 99% in {v['available_99']}"
            for v in verdicts]  # fmt: skip


def unavailable_lines(rows, below: float = 0.99) -> list[str]:
    """The rows whose tracker is available less than ``below`` of the time, and why."""
    low = [r for r in rows if not r.summaries[0].availability >= below]
    lines = [f"tracker available >= {below:.0%} in {len(rows) - len(low)} of {len(rows)} runs" + ("" if not low else
             "; the others (seconds after the first per status; initialisations, losses, mirror flips done/refused):")]
    for r in low:
        where = ", ".join(f"{k} {v:.1f} s" for k, v in r.unavailable_s.items()) or "-"
        e = r.events
        lines.append(f"  {r.take:34} {r.pose:16} {r.sigma_px:3.0f} px {r.summaries[0].availability:6.1%}: {where}; "
                     f"{e.get('initializations', 0)} init, {e.get('lost', 0)} lost, "
                     f"{e.get('mirror_flips', 0)}/{e.get('mirror_flips_refused', 0)} flips")  # fmt: skip
    return lines


def _mocap(args, rig) -> None:
    from f2f_track.app.bench import bench_mocap, mocap_verdicts
    from f2f_track.io.bvh import read_bvh

    for path in args.bvh:  # a bad take fails before the table starts
        read_bvh(path)
    n = len(args.bvh) * len(args.poses) * len(args.sigma_px)
    bar = Progress(unit="runs")
    rows = bench_mocap(rig, args.bvh, args.poses, args.sigma_px, args.seed, args.standoff_m, args.duration_s,
                       args.scheduler, args.workers, progress=lambda d: bar("mocap", d, n))  # fmt: skip
    bar.end()
    verdicts = mocap_verdicts(rows)
    print_table(mocap_table(rows, rig, args), mocap_verdict_lines(verdicts) + unavailable_lines(rows))
    write_rows_json(args.json, rows, verdicts=verdicts)


def run(args) -> None:
    from f2f_track.app.bench import bench_accuracy
    from f2f_track.sim.scenarios import SCENARIOS

    check_outputs([args.json], [*(args.rig or ()), *(args.bvh or ())], args.force)
    rig = resolve_rig(args.rig)
    if args.bvh:
        _mocap(args, rig)
        return
    n = len(args.sigma_px) * len(SCENARIOS)
    bar = Progress(unit="cells")
    rows = bench_accuracy(rig, args.sigma_px, args.seed, args.standoff_m, args.scheduler, args.workers,
                          progress=lambda d: bar("accuracy", d, n))  # fmt: skip
    bar.end()
    print_table(accuracy_table(rows, rig, args))
    write_rows_json(args.json, rows)
    if args.causal_bound:
        from f2f_track.app.bench import bench_causal_bound

        print_table(causal_bound_table(bench_causal_bound(rig, args.sigma_px, args.seed, args.standoff_m)))
