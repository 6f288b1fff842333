kind: blazepose
name: blazepose_full
detector: blazepose_detector.onnx
detector_sha256: 3d1c22868e6a85f1a2eedfc32f8995fa0ad8c34f2012cdb7d8031ee6c2f2a131
landmarks: blazepose_landmarks_full.onnx
landmarks_sha256: 78dba28c5dc92bac12823dde23ab18ed7babee1db2e413c9a47cc838d37b1b63
pcutoff: 0.5
min_detection_score: 0.5
min_presence: 0.5
white_balance_above_cast: 1.4
licence: Apache-2.0 (models/LICENSE.mediapipe, the licence file of the mediapipe wheel)
source: 'MediaPipe Pose (BlazePose, Google): pose_detection.tflite and pose_landmark_full.tflite of the
  mediapipe==0.10.21 wheel, converted by scripts/convert_blazepose.py'
description: 'The default model for real images: BlazePose''s person detector and "full" landmark
  model. On 28 real labelled people in crowded and occluded photos (f2f-track bench detector
  --labels): PCK@0.2 torso 0.70, left/right swaps 19 % of pairs (mostly people seen from behind),
  about 110 ms per crop, 12-13 stereo frames/s end to end with the tracker on 2 cores. Likelihood
  cut-off 0.5 (below it every keypoint was wrong). models/README.md has the measurements.'
