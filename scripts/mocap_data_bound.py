#!/usr/bin/env python3
"""How well can the data alone place a mocap body's shape? (issue 11's figures, measured).

For each take x pose x noise of the motion-capture grid: the rigid floor (the setpoint of the
take's mean body-frame shape against each frame's true setpoint) and a prior-free shape
estimated WITH THE TRUE BODY FRAME KNOWN in every frame (the per-keypoint median of the
triangulated keypoints mapped into the true body frame, frames after 1 s). Where even that is
far above the floor, only a prior can reach it.

    python scripts/mocap_data_bound.py [--rig calib/paper_640x480.yaml] [--seed 1]
"""

from __future__ import annotations

import argparse
import glob
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from f2f_track.app.evaluation import rigid_floor_errors
from f2f_track.io import load_rig
from f2f_track.io.bvh import read_bvh
from f2f_track.sim.detector import DetectorModel
from f2f_track.sim.mocap import mocap_scenario, take_keypoints
from f2f_track.stereo import triangulate

POSES = ("upright_facing", "upright_away", "inverted_facing", "side_on", "prone_facing")
MOCAP = Path(__file__).resolve().parent.parent.parent / "shared" / "data" / "mocap"


def one(job):
    rig_paths, path, pose, sigma, seed = job
    rig = load_rig(*rig_paths)
    sc = mocap_scenario(take_keypoints(read_bvh(path)), rig, pose, DetectorModel(sigma_px=sigma), seed, 30.0)
    after = sc.t_s >= 1.0
    truth = sc.true_setpoint_px(2.0)
    floor = float(np.median(rigid_floor_errors(sc.shape_body, truth, rig.left, 2.0)[after]))
    pts = []
    for j in np.flatnonzero(after):
        cam2body = np.linalg.inv(sc.body2cam[j])
        pts.append(triangulate(rig, sc.left[j], sc.right[j]).P_cam @ cam2body[:3, :3].T + cam2body[:3, 3])
    shape = np.nanmedian(np.array(pts), axis=0)
    if np.isnan(shape).any():
        return Path(path).stem, pose, sigma, floor, float("inf")
    data = rigid_floor_errors(np.broadcast_to(shape, sc.shape_body.shape), truth, rig.left, 2.0)
    return Path(path).stem, pose, sigma, floor, float(np.median(data[after]))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rig", nargs="+", default=["calib/paper_640x480.yaml"])
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    takes = sorted(glob.glob(str(MOCAP / "*.bvh")))
    if not takes:
        raise SystemExit(f"no takes in {MOCAP}")
    jobs = [(args.rig, t, p, s, args.seed) for t in takes for p in POSES for s in (2.0, 10.0)]
    with ProcessPoolExecutor(2) as ex:
        rows = list(ex.map(one, jobs))
    for take, pose, sigma, floor, data in rows:
        print(f"{take[:22]:22} {pose:16} {sigma:4.0f} px  floor {floor:6.1f}  known-pose data-only {data:7.1f} "
              f"({data / floor:5.2f}x)")  # fmt: skip
    for sigma, limit in ((2.0, 1.5), (10.0, 2.0)):
        r = [d / f for (_, _, s, f, d) in rows if s == sigma]
        within = sum(x <= limit for x in r)
        print(f"{sigma:.0f} px: the data alone within {limit}x of the floor in {within} of {len(r)}")


if __name__ == "__main__":
    main()
