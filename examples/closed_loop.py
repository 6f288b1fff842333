"""The tracker closing the loop: its twist moves a simulated robot, the robot's odometry goes
back in as camera_motion, and the robot ends face to face with the diver.

Run: python examples/closed_loop.py   (about 10 s)
"""

import f2f_track as f2f
from f2f_track.sim.detector import DetectorModel
from f2f_track.sim.servo import ServoSpec, run_servo, summarize_servo

rig = f2f.load_rig("calib/paper_640x480.yaml")
# the robot starts 3.5 m from a hovering diver, 35 degrees off to the side; detections with 10 px
# of noise, outliers, swaps, dropouts; the vehicle's odometry (5 % error) is given to the tracker
for camera_motion in ("odometry", "none"):
    spec = ServoSpec(pose="upright_facing", detector=DetectorModel(sigma_px=10.0), camera_motion=camera_motion)
    run = run_servo("tracker", rig, spec, seed=1)
    s = summarize_servo(run)
    print(
        f"camera motion {camera_motion:8}: face to face after {s.time_to_face_s:.1f} s, "
        f"{s.face_frac_second_half:.0%} of the second half; closest {s.min_distance_m:.2f} m; "
        f"mirror flips {run.stats.get('mirror_flips', 0)}"
    )
