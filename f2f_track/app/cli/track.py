"""``f2f-track track``: keypoints detected in stereo images (folders, videos or a bag), tracked,
written as a log (and overlays, a TUM trajectory, a result bag)."""

from __future__ import annotations

import contextlib
from pathlib import Path

import numpy as np

from f2f_track.app.cli.common import DEFAULT_RIG_HELP, add_force, add_rig, finite, positive, resolve_rig
from f2f_track.app.progress import Progress
from f2f_track.detect import DEFAULT_MODEL
from f2f_track.io.outputs import check_bag_output, check_output_folder, check_outputs

__all__ = ["add_parser", "run"]


def add_parser(sub) -> None:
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
    tr.add_argument("--cam2vehicle", type=finite, nargs=16, metavar="M",
                    help="with --out-bag: the camera-to-vehicle transform, 16 numbers row-major "
                         "(default: identity)")  # fmt: skip
    add_rig(tr, default=f"{DEFAULT_RIG_HELP}; with --bag, the bag's camera_info")
    tr.add_argument("--model", type=Path, default=DEFAULT_MODEL,
                    help="keypoint model: an .onnx with its card beside it, or a .card.yaml (default: MoveNet "
                         "Thunder, for real images)")  # fmt: skip
    tr.add_argument("--out", type=Path, default=Path("track_out"), help="folder for log.jsonl and overlays")
    add_force(tr)
    tr.add_argument("--overlays", action="store_true", help="write overlay PNGs of keypoints, setpoint, status")
    tr.add_argument("--overlay-video", type=Path, help="write the overlays as a Motion-JPEG .avi too")
    tr.add_argument("--rate-hz", type=positive, default=15.0, help="frame rate of image folders, Hz")
    tr.add_argument("--standoff-m", type=positive, default=2.0, help="desired standoff distance, metres")
    tr.add_argument("--sigma-px", type=positive, default=10.0, help="detector noise the tracker assumes, pixels")
    tr.set_defaults(func=run)


def _frames_and_rig(args):
    """The stereo frames of the command's source, and the rig they are seen through."""
    from f2f_track.errors import ImageError
    from f2f_track.io.images import folder_pairs, video_pairs

    if args.bag is not None:
        from f2f_track.ros.bag import BagPairs, info_topic, rig_from_bag

        if not (args.left_topic and args.right_topic):
            raise ImageError("--bag needs --left-topic and --right-topic")
        frames = BagPairs(args.bag, args.left_topic, args.right_topic)
        if args.rig is None:
            infos = args.info_topics or (info_topic(args.left_topic), info_topic(args.right_topic))
            return frames, rig_from_bag(args.bag, *infos)
        return frames, resolve_rig(args.rig)
    if args.left is None or args.right is None:
        raise ImageError("give --left and --right (image folders or videos), or --bag")
    rig = resolve_rig(args.rig)
    frames = folder_pairs(args.left, args.right, args.rate_hz) if args.left.is_dir() else \
        video_pairs(args.left, args.right, args.rate_hz)  # fmt: skip
    return frames, rig


def run(args) -> None:
    from f2f_track.app.image_replay import track_images
    from f2f_track.detect import load_detector
    from f2f_track.errors import ImageError
    from f2f_track.tracker import Tracker

    check_output_folder(args.out, ["log.jsonl", "tracker.tum"], [args.left, args.right, args.bag, args.model],
                        args.force)  # fmt: skip
    check_outputs([args.overlay_video], [args.left, args.right, args.bag], args.force)
    if args.out_bag is not None:
        if args.bag is None:
            raise ImageError("--out-bag needs --bag")
        check_bag_output(args.out_bag, [args.bag], args.force)
    frames, rig = _frames_and_rig(args)
    detector = load_detector(args.model)
    args.out.mkdir(parents=True, exist_ok=True)
    log_path = args.out / "log.jsonl"
    result_bag = contextlib.nullcontext()
    if args.out_bag is not None:
        from f2f_track.ros import RosFrames
        from f2f_track.ros.bag import ResultBag

        cam2vehicle = np.eye(4) if args.cam2vehicle is None else np.reshape(args.cam2vehicle, (4, 4))
        result_bag = ResultBag(args.out_bag, RosFrames(cam2vehicle=cam2vehicle))
    bar = Progress()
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
