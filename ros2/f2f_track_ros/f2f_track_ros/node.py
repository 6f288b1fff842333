"""The f2f_track ROS 2 node: thin rclpy wiring around f2f_track.ros.NodeCore.

Subscribes to the left and right images (Image or CompressedImage) and their CameraInfo, in
approximate-time synchronisation, and optionally the vehicle's Odometry; publishes
~/diver_pose, ~/camera_twist, ~/vehicle_twist, ~/keypoints, ~/status and /tf
(f2f_track.ros.TOPICS). Every conversion and the per-frame work live in f2f_track.ros, tested
there on rosbags' message types; this file only moves messages. rclpy is not installable on the
project's machines: this node has not been run there.
"""

from __future__ import annotations

import numpy as np
import rclpy
from cv_bridge import CvBridge
from message_filters import ApproximateTimeSynchronizer, Subscriber
from nav_msgs.msg import Odometry
from rclpy.node import Node
from sensor_msgs.msg import CameraInfo, CompressedImage, Image
from tf2_msgs.msg import TFMessage

from f2f_track.detect import load_detector
from f2f_track.ros import TOPICS, NodeCore, RclpyTypes, RosFrames


class F2FTrackNode(Node):
    def __init__(self):
        super().__init__("f2f_track")
        p = {name: self.declare_parameter(name, default).value for name, default in (
            ("left_image_topic", "/stereo/left/image_raw"), ("right_image_topic", "/stereo/right/image_raw"),
            ("left_info_topic", "/stereo/left/camera_info"), ("right_info_topic", "/stereo/right/camera_info"),
            ("compressed", False), ("odometry_topic", ""), ("camera_motion_from_command", False), ("model", ""),
            ("standoff_m", 2.0), ("sigma_px", 10.0),
            ("sync_slop_s", 0.01), ("camera_frame", "camera_left_optical"), ("diver_frame", "diver"),
            ("vehicle_frame", "base_link"), ("cam2vehicle", [float(v) for v in np.eye(4).ravel()]))}  # fmt: skip
        frames = RosFrames(p["camera_frame"], p["diver_frame"], p["vehicle_frame"],
                           np.array(p["cam2vehicle"], dtype=np.float64).reshape(4, 4))  # fmt: skip
        detector = load_detector(p["model"] or None)
        self.core = NodeCore(detector, RclpyTypes(), frames, command_as_motion=bool(p["camera_motion_from_command"]),
                             standoff_m=p["standoff_m"], sigma_px=p["sigma_px"])  # fmt: skip
        self.bridge = CvBridge()
        self.compressed = bool(p["compressed"])
        image_type = CompressedImage if self.compressed else Image
        subs = [Subscriber(self, image_type, p["left_image_topic"]),
                Subscriber(self, image_type, p["right_image_topic"]),
                Subscriber(self, CameraInfo, p["left_info_topic"]),
                Subscriber(self, CameraInfo, p["right_info_topic"])]  # fmt: skip
        self.sync = ApproximateTimeSynchronizer(subs, queue_size=10, slop=float(p["sync_slop_s"]))
        self.sync.registerCallback(self.on_frame)
        self.odometry = None
        if p["odometry_topic"]:
            self.create_subscription(Odometry, p["odometry_topic"], self.on_odometry, 50)
        types = RclpyTypes().types
        self.pubs = {name: self.create_publisher(types[msgtype] if name != "/tf" else TFMessage,
                                                 name if name.startswith("/") else f"~/{name}", 10)
                     for name, msgtype in TOPICS.items()}  # fmt: skip

    def on_odometry(self, msg: Odometry) -> None:
        self.odometry = msg  # the latest; the core differences consecutive frames' odometry

    def _bgr(self, msg) -> np.ndarray:
        if self.compressed:
            return self.bridge.compressed_imgmsg_to_cv2(msg, "bgr8")
        return self.bridge.imgmsg_to_cv2(msg, "bgr8")

    def on_frame(self, left, right, left_info, right_info) -> None:
        t_ns = left.header.stamp.sec * 1_000_000_000 + left.header.stamp.nanosec
        try:
            out = self.core.process(t_ns, self._bgr(left), self._bgr(right), left_info, right_info, self.odometry)
        except Exception as exc:  # a bad frame never stops the node: report it and go on
            self.get_logger().warning(f"frame at {t_ns} ns: {exc}")
            return
        for name, msg in out.items():
            self.pubs[name].publish(msg)


def main(args=None) -> None:
    rclpy.init(args=args)
    node = F2FTrackNode()
    try:
        rclpy.spin(node)
    finally:
        node.destroy_node()
        rclpy.shutdown()


if __name__ == "__main__":
    main()
