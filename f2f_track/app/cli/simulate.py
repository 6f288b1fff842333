"""``f2f-track simulate``: scenario logs with ground truth, or a motion-capture take as the diver."""

from __future__ import annotations

from pathlib import Path

from f2f_track.app.cli.common import add_force, add_rig, poses, positive, resolve_rig, seed, usage_error
from f2f_track.io.outputs import check_output_folder

__all__ = ["add_parser", "run"]


def add_parser(sub) -> None:
    sim = sub.add_parser("simulate", help="write scenario logs with ground truth")
    sim.add_argument("scenarios", nargs="*", help="scenario names (default: all)")
    sim.add_argument("--out", type=Path, required=True, help="folder; one <scenario>.jsonl each")
    add_force(sim)
    add_rig(sim)
    sim.add_argument("--sigma-px", type=positive, default=10.0, help="detector noise per axis, pixels at 640 px width")
    sim.add_argument("--duration-s", type=positive, help="length, seconds (default: the scenario's)")
    sim.add_argument("--rate-hz", type=positive, default=15.0, help="frame rate, Hz")
    sim.add_argument("--seed", type=seed, default=0, help="random seed")
    sim.add_argument("--bvh", type=Path, help="a motion-capture take (BVH) as the diver instead of the scenarios")
    sim.add_argument("--pose", nargs="+", default=["upright_facing"], choices=poses(),
                     help="with --bvh: the diver pose(s)")  # fmt: skip
    sim.add_argument("--distance-m", type=positive, default=2.5, help="with --bvh: distance to the diver, metres")
    sim.set_defaults(func=run)


def run(args) -> None:
    import dataclasses

    from f2f_track.io.log import write_log
    from f2f_track.sim.detector import DetectorModel
    from f2f_track.sim.scenarios import SCENARIOS, make_scenario

    unknown = [n for n in args.scenarios if n not in SCENARIOS]
    if unknown:
        usage_error(f"unknown scenario(s) {unknown}; expected some of {list(SCENARIOS)}")

    names = ([f"{args.bvh.stem}_{pose}.jsonl" for pose in args.pose] if args.bvh is not None
             else [f"{name}.jsonl" for name in args.scenarios or list(SCENARIOS)])  # fmt: skip
    check_output_folder(args.out, names, [args.bvh, *(args.rig or ())], args.force)
    rig = resolve_rig(args.rig)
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
