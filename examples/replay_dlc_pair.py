"""Replay a DeepLabCut CSV pair (left and right camera) through every method.

Run: python examples/replay_dlc_pair.py
The same from the command line: see examples/data/README.md. The CSVs carry a lab's own
bodypart names; the map says which is which. Without ground truth the methods are scored
against a setpoint labelled by hand, as the paper did.
"""

from pathlib import Path

import f2f_track as f2f
from f2f_track.app.replay import read_reference, replay
from f2f_track.io.deeplabcut import import_dlc_pair

data = Path("examples/data/dlc")
rig = f2f.load_rig("calib/paper_640x480.yaml")
log = import_dlc_pair(data / "left_cam.csv", data / "right_cam.csv", bodyparts=data / "bodyparts.yaml",
                      timestamps=data / "timestamps.txt", rig=rig)  # fmt: skip
report = replay(log, rig, standoff_m=2.0, reference_px=read_reference(data / "reference_setpoint.txt"))
print(f"{len(log)} frames, {log.t_s[-1] - log.t_s[0]:.1f} s, scored against the {report.against}")
for s in report.summaries.values():
    print(f"{s.method:10} estimate in {s.availability:6.1%} of frames, summed setpoint error median "
          f"{s.err_median_px:7.1f} px, {s.frames_per_s:5.0f} frames/s, {s.rejected} frames rejected")  # fmt: skip
