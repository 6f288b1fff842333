"""Write the example data in examples/data/ (run from the repository root; deterministic).

- side_on_10px.jsonl, occluded_2px.jsonl: simulated dives with ground truth (the demo's logs),
  the same as ``f2f-track simulate side_on --duration-s 20 --sigma-px 10 --seed 0`` and
  ``f2f-track simulate occluded --duration-s 20 --sigma-px 2 --seed 0``;
- dlc/: the first 10 s of side_on_10px as a DeepLabCut CSV pair with a lab's own bodypart
  names, the map onto f2f_track's keypoints, a timestamp file and a hand-labelled setpoint.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from f2f_track.io import load_rig
from f2f_track.io.deeplabcut import write_dlc_csv
from f2f_track.io.log import write_log
from f2f_track.keypoints import KEYPOINTS
from f2f_track.sim.detector import DetectorModel
from f2f_track.sim.scenarios import SCENARIOS, make_scenario

OUT = Path("examples/data")
SCORER = "simulated_by_f2f_track"  # not a DeepLabCut network: the simulator's detector model
LAB_NAMES = ("mid_eyes", "neck_base", "shoulder_left", "shoulder_right", "hip_left", "hip_right")


def main() -> None:
    rig = load_rig("calib/paper_640x480.yaml")
    OUT.mkdir(parents=True, exist_ok=True)
    logs = {}
    for name, sigma in (("side_on", 10.0), ("occluded", 2.0)):
        spec = dataclasses.replace(SCENARIOS[name], duration_s=20.0)
        sc = make_scenario(spec, rig, DetectorModel(sigma_px=sigma), seed=0)
        logs[name] = sc.to_log({"sigma_px": sigma, "seed": 0, "rate_hz": 15.0})
        write_log(OUT / f"{name}_{sigma:.0f}px.jsonl", logs[name])
    log = logs["side_on"]
    keep = log.t_s < 10.0
    dlc = OUT / "dlc"
    dlc.mkdir(exist_ok=True)
    # DeepLabCut reports every frame; a dropped frame is simply absent from the video, so the
    # frame index counts the frames kept and the timestamps carry the gaps
    write_dlc_csv(dlc / "left_cam.csv", LAB_NAMES, log.left[keep], scorer=SCORER)
    write_dlc_csv(dlc / "right_cam.csv", LAB_NAMES, log.right[keep], scorer=SCORER)
    (dlc / "timestamps.txt").write_text("# seconds, one per video frame\n" +
                                        "".join(f"{t:.6f}\n" for t in log.t_s[keep]))  # fmt: skip
    pairs = zip(LAB_NAMES, KEYPOINTS, strict=True)
    (dlc / "bodyparts.yaml").write_text("# our DeepLabCut bodypart: f2f_track keypoint\n" +
                                        "".join(f"{p}: {k}\n" for p, k in pairs))  # fmt: skip
    ref = log.true_setpoint_px(rig, 2.0)[np.flatnonzero(keep)[-1]]
    header = "stands in for a hand-labelled setpoint at a 2 m standoff; u_px v_px per keypoint: " + " ".join(KEYPOINTS)
    np.savetxt(dlc / "reference_setpoint.txt", np.round(ref, 1), fmt="%.1f", header=header)


if __name__ == "__main__":
    main()
