"""``f2f-track demo``: the shipped dives replayed through every method (``make demo``); with
``--images``, a rendered stereo dive through a keypoint model and the tracker."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from f2f_track.app.cli.common import add_force, positive, resolve_rig, seed
from f2f_track.app.cli.replay import add_replay_options, check_replay_outputs, replay_one
from f2f_track.app.progress import Progress
from f2f_track.detect import RENDER_MODEL
from f2f_track.io.outputs import atomic_image, check_output_folder

__all__ = ["add_parser", "run"]


def add_parser(sub) -> None:
    from f2f_track.sim.scenarios import SCENARIOS

    demo = sub.add_parser("demo", help="replay the shipped logs: the side-by-side table and the plots")
    demo.add_argument("--out", type=Path, default=Path("demo_out"), help="folder for the plots and metrics")
    add_force(demo)
    demo.add_argument("--images", action="store_true", help="render a stereo dive, detect keypoints, track")
    demo.add_argument("--model", type=Path, default=RENDER_MODEL,
                      help="with --images: the keypoint model (default: the render-trained one)")  # fmt: skip
    demo.add_argument("--duration-s", type=positive, default=10.0, help="with --images: length of the dive, seconds")
    demo.add_argument("--seed", type=seed, default=0, help="with --images: random seed")
    demo.add_argument("--scenario", default="side_on", choices=tuple(SCENARIOS), help="with --images: the dive")
    add_replay_options(demo)
    demo.set_defaults(func=run)


def _images(args) -> None:
    import dataclasses

    from f2f_track.app.image_replay import draw_overlay
    from f2f_track.app.render_eval import detect_dive
    from f2f_track.detect import load_detector
    from f2f_track.io.log import write_log
    from f2f_track.sim.detector import DetectorModel
    from f2f_track.sim.scenarios import SCENARIOS, make_scenario
    from f2f_track.tracker import Tracker

    out = args.out / f"images_{args.scenario}"
    check_replay_outputs(args, out, [args.model])
    check_output_folder(out, ["log.jsonl"], [args.model], args.force)
    rig = resolve_rig(None)
    detector = load_detector(args.model)
    spec = dataclasses.replace(SCENARIOS[args.scenario], duration_s=args.duration_s)
    scenario = make_scenario(spec, rig, DetectorModel(), seed=args.seed)
    (out / "overlays").mkdir(parents=True, exist_ok=True)
    tracker = Tracker(rig, standoff_m=args.standoff_m, sigma_px=args.sigma_px, pcutoff=detector.card.pcutoff)
    bar = Progress()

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
    replay_one(log, rig, args, out)


def run(args) -> None:
    from f2f_track.app.demo import DEMO_LOGS
    from f2f_track.io.log import read_log

    if args.images:
        _images(args)
        return
    print("f2f_track demo: the shipped logs replayed through the tracker, the Kalman baseline and the per-frame "
          "method (simulated dives with ground truth; `f2f-track simulate` made them)")  # fmt: skip
    for path in DEMO_LOGS:
        check_replay_outputs(args, args.out / path.stem, [path])
    for path in DEMO_LOGS:
        log = read_log(path)
        print()
        replay_one(log, log.rig, args, args.out / path.stem)
