"""An occlusion stress run: a diver hidden in ways the per-frame method cannot ride out.

Run: python examples/occlusion_stress.py
Each case is a simulated dive with ground truth at 2 px detector noise; the table shows, over
the occluded seconds, how often each method had an estimate and its median summed setpoint error.
"""

import numpy as np

import f2f_track as f2f
from f2f_track.app.evaluation import run_method
from f2f_track.sim.detector import DetectorModel
from f2f_track.sim.scenarios import BoxOccluder, Hide, ScenarioSpec, make_scenario

rig = f2f.load_rig("calib/paper_640x480.yaml")
cases = {  # name: (scenario, occluded from, to, seconds)
    "right hip behind a hand, both views": (ScenarioSpec(duration_s=10, occluders=(Hide(("right_hip",), 3, 7),)), 3, 7),
    "box sweeping across the torso": (ScenarioSpec(duration_s=12, occluders=(BoxOccluder(t0_s=3, t1_s=11),)), 3, 11),
    "face turned away (nose bridge gone)": (
        ScenarioSpec(duration_s=10, occluders=(Hide(("nose_bridge",), 2, 8, absent=True),)), 2, 8),
    "everything gone for 4 s": (ScenarioSpec(duration_s=12, occluders=(Hide(f2f.KEYPOINTS, 4, 8, absent=True),)), 4, 8),
}  # fmt: skip
print(f"{'case':38} {'method':10} {'estimate':>8} {'median px':>10}   statuses while occluded")
for name, (spec, t0, t1) in cases.items():
    sc = make_scenario(spec, rig, DetectorModel(sigma_px=2.0), seed=3)
    during = (sc.t_s >= t0) & (sc.t_s < t1)
    for method in ("tracker", "per-frame"):
        m = run_method(method, sc, standoff_m=2.0, sigma_px=2.0)
        err = m.setpoint_err_px[during]
        have = np.isfinite(err)
        statuses = {str(s): int(c) for s, c in zip(*np.unique(m.status[during], return_counts=True), strict=True)}
        median = f"{np.median(err[have]):10.1f}" if have.any() else f"{'-':>10}"
        print(f"{name:38} {method:10} {have.mean():8.0%} {median}   {statuses}")
