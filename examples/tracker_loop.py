"""The tracker in a perception loop: one stereo frame in, one estimate and a camera twist out.

Run: python examples/tracker_loop.py   (a generated scenario stands in for the detector)
"""

import f2f_track as f2f
from f2f_track.sim.detector import DetectorModel
from f2f_track.sim.scenarios import make_scenario

rig = f2f.load_rig("calib/paper_640x480.yaml")
frames = make_scenario("side_on", rig, DetectorModel(sigma_px=10.0), seed=0)  # keypoints as a detector gives them
tracker = f2f.Tracker(rig, standoff_m=2.0, sigma_px=10.0)
for t_s, left, right in zip(frames.t_s, frames.left, frames.right, strict=True):
    est = tracker.update(t_s, left, right)  # None: frame rejected, or not initialised yet
    if est is None or round(t_s * 15) % 30:
        continue
    command = tracker.ibvs(est)  # None: nothing to act on (a lost estimate, a keypoint behind the camera)
    if command is None:
        continue
    twist = command.twist  # (vx, vy, vz, wx, wy, wz) of the camera, m/s and rad/s
    print(
        f"{t_s:5.1f} s {est.status:9s} diver at {est.body2cam[2, 3]:.2f} m, "
        f"forward {twist[2]:+.2f} m/s, yaw rate {twist[4]:+.2f} rad/s {' '.join(est.flags)}"
    )
print("rejected frames:", dict(tracker.gate.rejected), "noticed:", dict(tracker.stats))
