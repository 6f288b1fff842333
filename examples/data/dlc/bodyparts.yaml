# our DeepLabCut bodypart: f2f_track keypoint
mid_eyes: nose_bridge
neck_base: neck
shoulder_left: left_shoulder
shoulder_right: right_shoulder
hip_left: left_hip
hip_right: right_hip
