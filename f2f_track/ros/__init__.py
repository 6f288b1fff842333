"""The ROS adapter, without ROS: message conversions and the node's per-frame work on the
``rosbags`` message types (:mod:`f2f_track.ros.messages`), and bags in and out
(:mod:`f2f_track.ros.bag`). The library imports none of it; the rclpy node (``ros2/``) is a thin
layer on top."""

from f2f_track.ros.messages import (
    TOPICS,
    NodeCore,
    RclpyTypes,
    RosFrames,
    camera_motion_from_odometry,
    result_messages,
    rig_from_camera_info,
    ros_pose_covariance,
    stamp_ns,
    typestore,
)

__all__ = ["RosFrames", "rig_from_camera_info", "ros_pose_covariance", "result_messages", "TOPICS",
           "camera_motion_from_odometry", "typestore", "stamp_ns", "NodeCore", "RclpyTypes"]  # fmt: skip
