kind: blazepose
name: blazepose_full
detector: blazepose_detector.onnx
detector_sha256: 30442aa8c887dc0bff84532dcfeab21eea4857162c6ff024d0ee8c3ea53ad606
landmarks: blazepose_landmarks_full.onnx
landmarks_sha256: 89aa6ceadcf19f2858115ba14eee2af23dfa1461991eea2e4a8605a9c62fcd7a
pcutoff: 0.5
min_detection_score: 0.5
min_presence: 0.5
white_balance_above_cast: 1.4
licence: Apache-2.0 (models/LICENSE.mediapipe, the licence file of the mediapipe wheel)
source: 'MediaPipe Pose (BlazePose, Google): pose_detection.tflite and pose_landmark_full.tflite of the
  mediapipe==0.10.21 wheel, converted by scripts/convert_blazepose.py'
description: 'BlazePose''s person detector and "full" landmark
  model. On 28 real labelled people in crowded and occluded photos (f2f-track bench detector
  --labels): PCK@0.2 torso 0.70, left/right swaps 19 % of pairs (mostly people seen from behind),
  about 110 ms per crop, 13.6-15.8 stereo frames/s end to end with the tracker on 2 cores. Likelihood
  cut-off 0.5 (below it every keypoint was wrong). models/README.md has the measurements.'
