name: f2f_diver_small
input_size:
- 256
- 192
input_layout: NCHW
channel_order: RGB
mean:
- 0.485
- 0.456
- 0.406
std:
- 0.229
- 0.224
- 0.225
output_layout: pytorch
stride: 4
bodyparts:
- nose_bridge
- neck
- left_shoulder
- right_shoulder
- left_hip
- right_hip
scores_output: scores
letterbox: true
pcutoff: 0.05
description: 'A small heatmap network (428414 parameters) trained by scripts/train_keypoints.py (seed
  0, 4000 steps, 8000 images, 43 min on 2 CPU cores) ONLY on divers rendered by f2f_track.sim.render.
  On held-out renders (seed 1000, 640x480): mean error 6.2 px on visible keypoints, PCK@10px 0.87, 16
  ms per stereo pair on this CPU. It FAILS ON REAL PHOTOS: PCK@0.2 torso 0.01 on 28 real labelled
  people (f2f-track bench detector --labels; BlazePose 0.70), left/right swapped in 59 % of pairs.
  For the synthetic demo only; the default for real images is movenet_thunder (models/README.md).'
