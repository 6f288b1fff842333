"""From a ROS 2 bag to robot commands and back, as a user would run it, with the figures.

1. Render a dive (a simulated scenario) and record it as a rosbag2 (MCAP) the way a stereo driver
   does: both cameras' ``image_raw`` and ``camera_info``.
2. ``f2f-track track --bag ... --out-bag``: the rig from the bag's camera_info, the detector and
   the tracker on every frame, the JSON log and the result bag.
3. Read the result bag back with rosbags' standard types: topics, types, message counts, and the
   largest difference between each message and the JSON log's estimate of the same frame.
4. ``f2f-track replay`` of the log, which has no ground truth: the table of what can be known.

    python scripts/bag_roundtrip.py OUT_DIR [--frames 90] [--scenario station_keeping] [--seed 3]

Needs the ``bags`` extra (rosbags).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

import numpy as np

from f2f_track.app.cli import main as cli
from f2f_track.detect import RENDER_MODEL
from f2f_track.io import load_rig
from f2f_track.io.log import read_log
from f2f_track.io.shipped import shipped
from f2f_track.ros.bag import read_bag_messages, write_stereo_bag
from f2f_track.sim.detector import DetectorModel
from f2f_track.sim.scenarios import SCENARIOS, make_scenario
from f2f_track.sim.scenes import scenario_frames


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out", type=Path)
    ap.add_argument("--frames", type=int, default=90)
    ap.add_argument("--scenario", default="station_keeping", choices=tuple(SCENARIOS))
    ap.add_argument("--seed", type=int, default=3)
    args = ap.parse_args()
    rig = load_rig(shipped("calib", "paper_640x480.yaml"))
    spec = dataclasses.replace(SCENARIOS[args.scenario], duration_s=args.frames / 15.0)
    sc = make_scenario(spec, rig, DetectorModel(), seed=args.seed)
    args.out.mkdir(parents=True, exist_ok=True)
    dive, results, track_out = args.out / "dive", args.out / "results", args.out / "track"
    n = write_stereo_bag(dive, scenario_frames(sc, seed=args.seed), rig)
    print(f"1. wrote {dive}: {n} stereo frames, /stereo/{{left,right}}/{{image_raw,camera_info}}")

    argv = ["track", "--bag", str(dive), "--left-topic", "/stereo/left/image_raw", "--right-topic",
            "/stereo/right/image_raw", "--model", str(RENDER_MODEL), "--out", str(track_out), "--out-bag",
            str(results), "--force"]  # fmt: skip
    print("2. f2f-track " + " ".join(argv))
    if cli(argv) != 0:
        return 1
    log = read_log(track_out / "log.jsonl")

    def by_t(t_ns: int):  # the log's float seconds hold a bag stamp to a quarter of a microsecond
        j = int(np.argmin(np.abs(log.t_s - t_ns / 1e9)))
        assert abs(log.t_s[j] - t_ns / 1e9) < 1e-6, t_ns
        return log.estimates[j], log.commands[j]

    types, got = read_bag_messages(results)
    print(f"3. {results}: topic, type, messages (the log: {len(log)} frames, "
          f"{sum(e is not None and e.status != 'lost' for e in log.estimates)} with an estimate)")  # fmt: skip
    for topic in sorted(types):
        print(f"   {topic:28} {types[topic]:46} {len(got.get(topic, [])):5d}")
    pos = rot = twist = 0.0
    for t_ns, msg in got.get("/f2f_track/diver_pose", []):
        est, _ = by_t(t_ns)
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        pos = max(pos, float(np.abs(np.array([p.x, p.y, p.z]) - est.body2cam[:3, 3]).max()))
        R = _rotation(q.x, q.y, q.z, q.w)
        rot = max(rot, float(np.abs(R - est.body2cam[:3, :3]).max()))
    for t_ns, msg in got.get("/f2f_track/camera_twist", []):
        _, cmd = by_t(t_ns)
        v, w = msg.twist.linear, msg.twist.angular
        twist = max(twist, float(np.abs(np.array([v.x, v.y, v.z, w.x, w.y, w.z]) - cmd.twist).max()))
    print(f"   against the JSON log, largest difference: position {pos:.1e} m, rotation matrix {rot:.1e}, "
          f"camera twist {twist:.1e}")  # fmt: skip

    print(f"4. f2f-track replay {track_out / 'log.jsonl'} (no ground truth)")
    return cli(["replay", str(track_out / "log.jsonl"), "--method", "tracker"])


def _rotation(x: float, y: float, z: float, w: float) -> np.ndarray:
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])  # fmt: skip


if __name__ == "__main__":
    sys.exit(main())
