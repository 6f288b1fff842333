f2f_track:
  ros__parameters:
    left_image_topic: /stereo/left/image_raw
    right_image_topic: /stereo/right/image_raw
    left_info_topic: /stereo/left/camera_info
    right_info_topic: /stereo/right/camera_info
    compressed: false            # true: sensor_msgs/CompressedImage on the image topics
    odometry_topic: ""           # nav_msgs/Odometry of the vehicle, for camera_motion; "" = none
    camera_motion_from_command: false  # without odometry: the published camera twist, integrated, as camera_motion
    model: ""                    # "" = the default model for real images (MoveNet Thunder)
    standoff_m: 2.0
    sigma_px: 10.0
    sync_slop_s: 0.01            # approximate-time synchronisation of the four topics
    camera_frame: camera_left_optical
    diver_frame: diver
    vehicle_frame: base_link
    cam2vehicle: [0.0, 0.0, 1.0, 0.0,    # camera z forward -> vehicle x forward (REP-103)
                  -1.0, 0.0, 0.0, 0.0,
                  0.0, -1.0, 0.0, 0.0,
                  0.0, 0.0, 0.0, 1.0]
