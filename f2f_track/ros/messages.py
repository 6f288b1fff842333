"""ROS 2 messages in and out, without ROS: conversions on the ``rosbags`` message types.

In: a :class:`~f2f_track.StereoRig` from the two ``sensor_msgs/CameraInfo`` of a stereo pair
(:func:`rig_from_camera_info`: read and checked as the camera_info YAML files are, the
extrinsics recovered from ``R`` and ``P``, :mod:`f2f_track.io.calib.ros`), and
``camera_motion`` from two ``nav_msgs/Odometry`` poses (:func:`camera_motion_from_odometry`).

Out (:func:`result_messages`), per frame with an estimate:

- ``~/diver_pose`` ``geometry_msgs/PoseWithCovarianceStamped``: ``body2cam`` in the left
  optical frame (``header.frame_id`` = the camera frame); the covariance reordered to ROS's
  ``(x, y, z, rot x, rot y, rot z)`` about the parent frame's fixed axes
  (:func:`ros_pose_covariance`);
- ``~/camera_twist`` ``geometry_msgs/TwistStamped``: the IBVS twist of the left camera, in its
  optical frame; ``~/vehicle_twist``: the same mapped into the vehicle frame through
  ``cam2vehicle`` (:func:`f2f_track.geometry.se3.twist_to_vehicle`);
- ``/tf`` ``tf2_msgs/TFMessage``: camera -> ``diver`` (the body frame);
- ``~/keypoints`` ``visualization_msgs/MarkerArray``: the six keypoints (features with their
  depths) and the setpoint's six, as 3-D spheres in the camera frame (RViz and Foxglove show
  both), and the body's skeleton as line lists;
- ``~/status`` ``diagnostic_msgs/DiagnosticArray``: the status as the level (tracking OK,
  initializing and coasting WARN, lost ERROR; no estimate: STALE), the flags, ambiguity.

The ROS 2 node (``ros2/``) only wires these to rclpy; ``f2f-track track --bag ... --out-bag``
writes them into a rosbag2 (MCAP).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from f2f_track.geometry.rig import StereoRig

__all__ = ["RosFrames", "camera_info_message", "rig_from_camera_info", "ros_pose_covariance", "result_messages",
           "TOPICS", "camera_motion_from_odometry", "typestore", "stamp_ns", "NodeCore", "RclpyTypes"]  # fmt: skip

#: output topic -> message type
TOPICS = {
    "diver_pose": "geometry_msgs/msg/PoseWithCovarianceStamped",
    "camera_twist": "geometry_msgs/msg/TwistStamped",
    "vehicle_twist": "geometry_msgs/msg/TwistStamped",
    "keypoints": "visualization_msgs/msg/MarkerArray",
    "status": "diagnostic_msgs/msg/DiagnosticArray",
    "/tf": "tf2_msgs/msg/TFMessage",
}
_LEVEL = {"tracking": 0, "initializing": 1, "coasting": 1, "lost": 2, None: 3}  # OK WARN ERROR STALE
_SKELETON = [(0, 1), (1, 2), (1, 3), (2, 4), (3, 5), (4, 5)]


def typestore():
    """rosbags' ROS 2 Humble message types (``pip install 'f2f_track[bags]'``)."""
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_HUMBLE)


def stamp_ns(header) -> int:
    return int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)


@dataclass(frozen=True)
class RosFrames:
    """Frame names: the left optical frame (the pose's and twists' parent), the diver's body
    frame (tf child), the vehicle frame; ``cam2vehicle`` (4, 4) maps camera into vehicle
    coordinates."""

    camera: str = "camera_left_optical"
    diver: str = "diver"
    vehicle: str = "base_link"
    cam2vehicle: np.ndarray = field(default_factory=lambda: np.eye(4))


def _camera_info_doc(msg, source: str):
    """A ``sensor_msgs/CameraInfo`` as the mapping a camera_info YAML file holds."""
    from f2f_track.io.yaml_fields import Doc

    mat = lambda a, rows, cols: {"rows": rows, "cols": cols, "data": [float(v) for v in np.ravel(a)]}  # noqa: E731
    d = np.ravel(msg.d)
    fields = {"image_width": int(msg.width), "image_height": int(msg.height),
              "distortion_model": str(msg.distortion_model), "camera_matrix": mat(msg.k, 3, 3),
              "distortion_coefficients": mat(d, 1, d.size), "rectification_matrix": mat(msg.r, 3, 3),
              "projection_matrix": mat(msg.p, 3, 4)}  # fmt: skip
    return Doc(fields, source)


def camera_info_message(ts, rig: StereoRig, view: str, header):
    """The ``sensor_msgs/CameraInfo`` of one camera of ``rig`` (``view``: ``"left"`` or
    ``"right"``), with the rectification ``R`` and projection ``P`` of the pair, as a stereo
    driver publishes them: :func:`rig_from_camera_info` reads the rig back from the two."""
    from f2f_track.io.calib.ros import ros_distortion

    if view not in ("left", "right"):
        raise ValueError(f"view must be 'left' or 'right', got {view!r}")
    cam = rig.left if view == "left" else rig.right
    rect = rig.rectification
    R, P = (rect.R1, rect.P1) if view == "left" else (rect.R2, rect.P2)
    model, D = ros_distortion(cam)
    D = np.asarray(D, dtype=np.float64)
    CameraInfo, ROI = ts.types["sensor_msgs/msg/CameraInfo"], ts.types["sensor_msgs/msg/RegionOfInterest"]
    return CameraInfo(header=header, height=cam.size[1], width=cam.size[0], distortion_model=model, d=D,
                      k=cam.K.ravel().astype(np.float64), r=np.asarray(R, dtype=np.float64).ravel(),
                      p=np.asarray(P, dtype=np.float64).ravel(), binning_x=0, binning_y=0,
                      roi=ROI(x_offset=0, y_offset=0, height=0, width=0, do_rectify=False))  # fmt: skip


def rig_from_camera_info(left, right, source: str = "camera_info") -> StereoRig:
    """The rig of a stereo pair's two ``sensor_msgs/CameraInfo``, checked as the camera_info
    YAML files are (:func:`f2f_track.io.calib.ros.rig_from_docs`)."""
    from f2f_track.io.calib.ros import rig_from_docs

    return rig_from_docs(_camera_info_doc(left, f"{source} (left)"), _camera_info_doc(right, f"{source} (right)"))


def ros_pose_covariance(body2cam: np.ndarray, covariance: np.ndarray) -> np.ndarray:
    """Our covariance (rotation first, a right perturbation ``body2cam Exp(xi)``) as ROS's:
    translation first, ``(x, y, z)`` of the position and rotations about the parent frame's fixed
    axes. To first order ``delta_p = R rho`` and ``delta_theta = R phi`` for ``xi = (phi, rho)``."""
    R = np.asarray(body2cam, dtype=np.float64)[:3, :3]
    J = np.zeros((6, 6))
    J[:3, 3:] = R  # position from rho
    J[3:, :3] = R  # fixed-axis rotation from phi
    return J @ np.asarray(covariance, dtype=np.float64) @ J.T


def _quaternion_xyzw(R: np.ndarray) -> tuple[float, float, float, float]:
    import gtsam

    q = gtsam.Rot3(np.asarray(R, dtype=np.float64)).toQuaternion()
    return float(q.x()), float(q.y()), float(q.z()), float(q.w())


def _header(ts, t_ns: int, frame: str):
    Header, Time = ts.types["std_msgs/msg/Header"], ts.types["builtin_interfaces/msg/Time"]
    sec, nsec = divmod(int(t_ns), 1_000_000_000)
    return Header(stamp=Time(sec=sec, nanosec=nsec), frame_id=frame)


def _twist(ts, header, v):
    T, V3 = ts.types["geometry_msgs/msg/Twist"], ts.types["geometry_msgs/msg/Vector3"]
    Tw = ts.types["geometry_msgs/msg/TwistStamped"]
    v = [float(x) for x in v]
    return Tw(header=header, twist=T(linear=V3(x=v[0], y=v[1], z=v[2]), angular=V3(x=v[3], y=v[4], z=v[5])))


def _markers(ts, header, est):
    M, MA, P = (ts.types[n] for n in ("visualization_msgs/msg/Marker", "visualization_msgs/msg/MarkerArray",
                                      "geometry_msgs/msg/Point"))  # fmt: skip
    Pose, Q, V3, C = (ts.types[n] for n in ("geometry_msgs/msg/Pose", "geometry_msgs/msg/Quaternion",
                                            "geometry_msgs/msg/Vector3", "std_msgs/msg/ColorRGBA"))  # fmt: skip
    Duration = ts.types["builtin_interfaces/msg/Duration"]
    out = []
    feats = _features_3d(est)
    setp = np.column_stack([np.asarray(est.setpoint_norm) * np.asarray(est.setpoint_depth_m)[:, None],
                            est.setpoint_depth_m])  # fmt: skip
    empty = np.zeros(0, np.uint8)
    for n, (ns, pts, rgba) in enumerate((("features", feats, (0.1, 0.4, 1.0, 1.0)),
                                         ("setpoint", setp, (1.0, 0.7, 0.0, 1.0)))):  # fmt: skip
        for kind, mtype, points in (("points", 7, pts), ("skeleton", 5, pts[np.array(_SKELETON).ravel()])):
            scale = V3(x=0.04, y=0.04, z=0.04) if mtype == 7 else V3(x=0.01, y=0.0, z=0.0)
            out.append(M(
                header=header, ns=f"{ns}_{kind}", id=n, type=mtype, action=0,
                pose=Pose(position=P(x=0.0, y=0.0, z=0.0), orientation=Q(x=0.0, y=0.0, z=0.0, w=1.0)), scale=scale,
                color=C(r=rgba[0], g=rgba[1], b=rgba[2], a=rgba[3]), lifetime=Duration(sec=0, nanosec=200_000_000),
                frame_locked=False, points=[P(x=float(a), y=float(b), z=float(c)) for a, b, c in points], colors=[],
                texture_resource="", texture=ts.types["sensor_msgs/msg/CompressedImage"](header=header, format="",
                                                                                         data=empty),
                uv_coordinates=[], text="", mesh_resource="",
                mesh_file=ts.types["visualization_msgs/msg/MeshFile"](filename="", data=empty),
                mesh_use_embedded_materials=False,
            ))  # fmt: skip
    return MA(markers=out)


def _features_3d(est) -> np.ndarray:
    """The six keypoints in 3-D in the camera frame: the shape placed by the pose (the features
    ``features_px`` and depths ``depth_m`` are their projection)."""
    body2cam, S = np.asarray(est.body2cam), np.asarray(est.shape_body)
    return S @ body2cam[:3, :3].T + body2cam[:3, 3]


def result_messages(ts, t_ns: int, est, command, frames: RosFrames = RosFrames()) -> dict:
    """The messages of one frame (topic name -> message; see the module). ``est`` None: only the
    status (STALE); ``command`` None (no IBVS step): no twists."""
    from f2f_track.geometry.se3 import twist_to_vehicle

    out = {"status": _status(ts, t_ns, est)}
    if est is None:
        return out
    header = _header(ts, t_ns, frames.camera)
    T = np.asarray(est.body2cam, dtype=np.float64)
    qx, qy, qz, qw = _quaternion_xyzw(T[:3, :3])
    Pose, Point, Q = (ts.types[n] for n in ("geometry_msgs/msg/Pose", "geometry_msgs/msg/Point",
                                            "geometry_msgs/msg/Quaternion"))  # fmt: skip
    PwC = ts.types["geometry_msgs/msg/PoseWithCovariance"]
    PwCS = ts.types["geometry_msgs/msg/PoseWithCovarianceStamped"]
    position = Point(x=float(T[0, 3]), y=float(T[1, 3]), z=float(T[2, 3]))
    pose = Pose(position=position, orientation=Q(x=qx, y=qy, z=qz, w=qw))
    cov = np.zeros((6, 6)) if est.covariance is None else ros_pose_covariance(T, est.covariance)
    out["diver_pose"] = PwCS(header=header, pose=PwC(pose=pose, covariance=cov.ravel().astype(np.float64)))
    if command is not None:
        out["camera_twist"] = _twist(ts, header, command.twist)
        out["vehicle_twist"] = _twist(ts, _header(ts, t_ns, frames.vehicle),
                                      twist_to_vehicle(np.asarray(command.twist, dtype=np.float64), frames.cam2vehicle))
    TS, Tf, V3 = ts.types["geometry_msgs/msg/TransformStamped"], ts.types["geometry_msgs/msg/Transform"], \
        ts.types["geometry_msgs/msg/Vector3"]  # fmt: skip
    tf = TS(header=header, child_frame_id=frames.diver,
            transform=Tf(translation=V3(x=float(T[0, 3]), y=float(T[1, 3]), z=float(T[2, 3])),
                         rotation=Q(x=qx, y=qy, z=qz, w=qw)))  # fmt: skip
    out["/tf"] = ts.types["tf2_msgs/msg/TFMessage"](transforms=[tf])
    out["keypoints"] = _markers(ts, header, est)
    return out


def _status(ts, t_ns: int, est):
    DA, DS, KV = (ts.types[n] for n in ("diagnostic_msgs/msg/DiagnosticArray", "diagnostic_msgs/msg/DiagnosticStatus",
                                        "diagnostic_msgs/msg/KeyValue"))  # fmt: skip
    status = None if est is None else est.status
    values = [KV(key="status", value=status or "no estimate")]
    if est is not None:
        values += [KV(key="orientation_ambiguous", value=str(bool(est.orientation_ambiguous)).lower()),
                   KV(key="flags", value=" ".join(est.flags)),
                   KV(key="distance_m", value=f"{est.body2cam[2][3]:.3f}")]  # fmt: skip
    level = _LEVEL[status]
    diag = DS(level=level, name="f2f_track: diver", message=status or "no estimate", hardware_id="", values=values)
    return DA(header=_header(ts, t_ns, ""), status=[diag])


def camera_motion_from_odometry(prev, now, cam2vehicle: np.ndarray):
    """``camera_motion`` (cam2prevcam, covariance) between two ``nav_msgs/Odometry`` messages of
    the vehicle (docs/conventions.md: ``inv(cam2vehicle) inv(vehicle2odom_prev) vehicle2odom_now
    cam2vehicle``); the covariance from the twist covariance over the interval (a first-order
    bound), rotation first."""
    import gtsam

    def pose(msg):
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        T = np.eye(4)
        T[:3, :3] = gtsam.Rot3.Quaternion(q.w, q.x, q.y, q.z).matrix()
        T[:3, 3] = (p.x, p.y, p.z)
        return T

    C = np.asarray(cam2vehicle, dtype=np.float64)
    D = np.linalg.inv(C) @ np.linalg.inv(pose(prev)) @ pose(now) @ C
    dt = max((stamp_ns(now.header) - stamp_ns(prev.header)) / 1e9, 0.0)
    tw = np.asarray(now.twist.covariance, dtype=np.float64).reshape(6, 6) * dt**2  # (v, w) order in ROS
    cov = np.block([[tw[3:, 3:], tw[3:, :3]], [tw[:3, 3:], tw[:3, :3]]]) + np.eye(6) * 1e-8
    return D, cov


class RclpyTypes:
    """The message classes of an rclpy install by their type names (``pkg/msg/Name``), looked up
    as rosbags' typestore's ``types`` are, so :func:`result_messages` builds rclpy messages too."""

    class _Lookup(dict):
        def __missing__(self, name: str):
            import importlib

            pkg, _, cls = name.split("/")
            value = getattr(importlib.import_module(f"{pkg}.msg"), cls)
            self[name] = value
            return value

    def __init__(self):
        self.types = self._Lookup()


class NodeCore:
    """The per-frame work of the ROS 2 node, without rclpy: both images and their camera_info in,
    the result messages out (:func:`result_messages`). The rig is built from the first pair of
    camera_info (and again if they change); ``cam2vehicle`` maps camera into vehicle coordinates;
    an odometry message of the vehicle per frame, if given, becomes the tracker's
    ``camera_motion``; without one, and with ``command_as_motion``, the camera twist published
    for the previous frame, integrated over the interval
    (:func:`f2f_track.motion.commanded_camera_motion`: the vehicle assumed to have moved as
    commanded, within 30 %; in the closed-loop simulation this took the hardest 10 px cases from
    3 of 9 to 9 of 9 face to face).

    Parameters
    ----------
    detector : object with ``stereo(left, right)``
        A :class:`~f2f_track.detect.KeypointDetector` (or MoveNet, BlazePose).
    types : object with ``types``
        Message classes: rosbags' typestore, or :class:`RclpyTypes` in the node.
    tracker_config : dict
        Keyword overrides of :class:`~f2f_track.TrackerConfig` (``standoff_m``, ``sigma_px``, ...);
        ``pcutoff`` defaults to the detector card's.
    """

    def __init__(self, detector, types, frames: RosFrames = RosFrames(), command_as_motion: bool = False,
                 **tracker_config):  # fmt: skip
        self.detector, self.types, self.frames = detector, types, frames
        self.command_as_motion = command_as_motion
        card = getattr(detector, "card", None)  # the cut-off its card chose from real photos, unless told
        self.tracker_config = {"pcutoff": card.pcutoff, **tracker_config} if card is not None else tracker_config
        self.tracker = None
        self.rig = None
        self._info_key = None
        self._odom = None
        self._last_command = None  # (t_s, camera twist) published for the previous frame
        self.stats = {"frames": 0, "estimates": 0, "camera_motion": 0}

    def _ensure_rig(self, left_info, right_info) -> None:
        from f2f_track.tracker import Tracker

        key = (tuple(np.asarray(left_info.k).ravel()), tuple(np.asarray(right_info.p).ravel()),
               tuple(np.asarray(left_info.d).ravel()), int(left_info.width), int(left_info.height))  # fmt: skip
        if key != self._info_key:
            self.rig = rig_from_camera_info(left_info, right_info)
            self.tracker = Tracker(self.rig, **self.tracker_config)
            self._info_key = key

    def process(self, t_ns: int, left_image: np.ndarray, right_image: np.ndarray, left_info, right_info,
                odometry=None) -> dict:  # fmt: skip
        """One synchronised stereo frame: BGR images (H, W, 3) uint8 and their camera_info.
        Returns ``{topic: message}`` (see :data:`TOPICS`)."""
        self._ensure_rig(left_info, right_info)
        from f2f_track.motion import commanded_camera_motion

        motion = None
        if odometry is not None:
            if self._odom is not None:
                motion = camera_motion_from_odometry(self._odom, odometry, self.frames.cam2vehicle)
                self.stats["camera_motion"] += 1
            self._odom = odometry
        elif self.command_as_motion and self._last_command is not None and t_ns / 1e9 > self._last_command[0]:
            motion = commanded_camera_motion(self._last_command[1], t_ns / 1e9 - self._last_command[0])
            self.stats["camera_motion"] += 1
        left, right = self.detector.stereo(left_image, right_image)
        est = self.tracker.update(t_ns / 1e9, left, right, camera_motion=motion)
        self.stats["frames"] += 1
        if est is not None and est.status == "lost":
            est = None
        self.stats["estimates"] += est is not None
        command = self.tracker.ibvs(est)
        self._last_command = None if command is None else (t_ns / 1e9, command.twist)
        return result_messages(self.types, t_ns, est, command, self.frames)
