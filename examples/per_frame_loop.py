"""The per-frame method in a perception loop, on synthetic detections.

Run: python examples/per_frame_loop.py
"""

import numpy as np

import f2f_track as f2f
from f2f_track.anthropometry import mean_shape
from f2f_track.sim.frames import add_pixel_noise, project_stereo, sway_sequence
from f2f_track.sim.poses import canonical_body2cam

rig = f2f.load_rig("calib/paper_640x480.yaml")
seq = sway_sequence(mean_shape(), canonical_body2cam("upright_facing", 2.5), duration_s=3.0, rate_hz=10.0)
rng = np.random.default_rng(0)
for t_s, P_cam in zip(seq.t_s, seq.P_cam, strict=True):
    left, right = (add_pixel_noise(d, rng, 2.0) for d in project_stereo(rig, P_cam))
    est = f2f.per_frame_setpoint(rig, left, right, standoff_m=2.0, t_s=t_s)
    if est is None:
        print(f"{t_s:5.2f} s  no estimate")
        continue
    e_px = np.linalg.norm(est.features_px - est.setpoint_px, axis=1).sum()
    print(f"{t_s:5.2f} s  diver at {est.body2cam[2, 3]:.2f} m, |s - s*| summed {e_px:7.1f} px")
