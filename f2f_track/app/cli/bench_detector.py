"""``f2f-track bench detector``: keypoint models' speed end to end; with ``--labels``, their
accuracy on labelled images."""

from __future__ import annotations

import json
from pathlib import Path

from f2f_track.app.cli.common import add_rig, count, resolve_rig, seed
from f2f_track.app.cli.tables import Column, Table, print_table
from f2f_track.io.outputs import atomic_text, check_outputs

__all__ = ["add_parser", "run", "labels_table"]


def add_parser(sub) -> None:
    bd = sub.add_parser("detector", help="keypoint model speed end to end; with --labels, accuracy on labelled images")
    add_rig(bd)
    bd.add_argument("--model", type=Path, nargs="+", default=None,
                    help="models (an .onnx with its card beside it, or a .card.yaml), side by side; default: the "
                         "default model for real images")  # fmt: skip
    bd.add_argument("--frames", type=count, default=90, help="rendered stereo frames to time end to end")
    bd.add_argument("--seed", type=seed, default=0, help="random seed")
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
    bd.set_defaults(func=run)


def _speed(args) -> None:
    from f2f_track.app.bench import bench_detector

    rig = resolve_rig(args.rig)
    for model in args.model or [None]:
        r = bench_detector(rig, model, args.frames, args.seed)
        print(f"detector bench: {r.model}, input {r.input_size[0]}x{r.input_size[1]}, rig {rig.size[0]}x{rig.size[1]}")
        print(f"  model alone     {r.images_per_s:7.1f} images/s")
        print(f"  detect a pair   median {r.detect_pair_median_ms:6.1f} ms (both views: preprocess, inference, decode)")
        print(f"  end to end      median {r.frame_median_ms:6.1f} ms, p99 {r.frame_p99_ms:6.1f} ms per stereo frame "
              f"(both views + tracker) = {r.frames_per_s:.1f} frames/s over {r.frames} rendered frames")  # fmt: skip


def _mapping(bodyparts):
    """``--bodyparts`` {bodypart: keypoint(s)} as {keypoint: (bodypart, ...)}."""
    from f2f_track.errors import LogFormatError
    from f2f_track.io.deeplabcut import parse_bodypart_map
    from f2f_track.keypoints import KEYPOINTS

    if bodyparts is None:
        return None
    mapping = {k: [] for k in KEYPOINTS}
    for part, targets in parse_bodypart_map(bodyparts).items():
        for t in (targets,) if isinstance(targets, str) else targets:
            if t not in mapping:
                raise LogFormatError(f"--bodyparts: {part!r} maps to {t!r}, not one of {KEYPOINTS}")
            mapping[t].append(part)
    return {k: tuple(v) for k, v in mapping.items() if v}


def labels_table(rows: list[dict]) -> Table:
    """Each model and look: PCK, the clear people's, detections, swaps, errors, speed."""
    table = Table((Column("model", "34"), Column("look", "10"), Column("people", "6d"), Column("PCK@0.2", "7.3f"),
                   Column("clear", "{:6.3f} n={:<2d}", head=">11"), Column("detected", "8.3f"),
                   Column("swaps", "{:5.3f} /{:<2d}", head=">9"), Column("apart", "{:5.3f} /{:<2d}", head=">9"),
                   Column("med err", "7.3f"), Column("ms/crop", "7.1f")))  # fmt: skip
    for r in rows:
        table.add(Path(r["model"]).name, r["look"], r["people"], r["pck"], (r["clear_pck"], r["clear_people"]),
                  r["detected_rate"], (r["swap_rate"], r["swap_pairs"]), (r["swap_rate_apart"], r["swap_pairs_apart"]),
                  r["median_error_torso"], r["ms_per_crop"])  # fmt: skip
    return table


def _details(rows: list[dict]) -> list[str]:
    lines = []
    for r in rows:
        lines.append(f"\n{Path(r['model']).name}, {r['look']}: PCK@0.2 per keypoint "
                     + ", ".join(f"{k} {v:.2f}" for k, v in r["pck_per_keypoint"].items()))
        lines.append(f"  likelihood    n    PCK  median error / torso (cut-off {r['pcutoff']})")
        lines += [f"  {lo:4.2f}-{hi:4.2f} {n:4d} {pck:6.2f} {med:8.3f}"
                  for lo, hi, n, pck, med in r["likelihood_table"]]  # fmt: skip
    return lines


def _labels(args) -> None:
    from f2f_track.app.bench import bench_detector_labels
    from f2f_track.errors import LogFormatError

    if args.images and len(args.images) != len(args.labels):
        raise LogFormatError(f"--images: give one folder per --labels file ({len(args.labels)}), or none")
    if args.json is not None:
        check_outputs([args.json], list(args.labels), args.force)
    rows = bench_detector_labels(args.model or [None], args.labels, args.images or None, _mapping(args.bodyparts),
                                 args.water, args.preprocess)  # fmt: skip
    print_table(labels_table(rows), _details(rows))
    if args.json is not None:
        atomic_text(args.json, json.dumps(rows, indent=1, default=float))
        print(f"wrote {args.json}")


def run(args) -> None:
    if args.labels:
        _labels(args)
    else:
        _speed(args)
