"""ROS 2 without ROS: the rig from a bag's camera_info, results written as a rosbag2 (MCAP) of
standard messages, read back with rosbags' types and compared with the JSON log."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("rosbags")

from f2f_track.ros import ros_pose_covariance, typestore

from .conftest import N_FRAMES


def test_the_ros_covariance_is_translation_first_about_the_parent_axes():
    import gtsam

    rng = np.random.default_rng(5)
    T = gtsam.Pose3(gtsam.Rot3.Expmap(rng.normal(size=3)), gtsam.Point3(*rng.normal(size=3)))
    C = np.diag([0.01, 0.02, 0.03, 0.1, 0.2, 0.3]) ** 2  # rotation first, body axes
    samples = rng.multivariate_normal(np.zeros(6), C, size=20000) * 1e-2  # small: first order
    C = C * 1e-4
    deltas = []
    for xi in samples:
        P = T.compose(gtsam.Pose3.Expmap(xi))
        dp = P.translation() - T.translation()
        dth = gtsam.Rot3.Logmap(P.rotation().compose(T.rotation().inverse()))  # fixed (parent) axes
        deltas.append(np.r_[dp, dth])
    emp = np.cov(np.array(deltas).T)
    np.testing.assert_allclose(ros_pose_covariance(T.matrix(), C), emp, rtol=0.05, atol=2e-8)  # sampling noise


def test_the_nodes_per_frame_core_gives_what_track_bag_gives(dive_bag, tmp_path):
    """The ROS 2 node's work, fed the bag's messages in order, equals the CLI's output bag."""
    from rosbags.highlevel import AnyReader
    from rosbags.image import message_to_cvimage

    from f2f_track.app.cli import main
    from f2f_track.detect import RENDER_MODEL, load_detector
    from f2f_track.ros import NodeCore

    bag = tmp_path / "results"
    assert main(["track", "--bag", str(dive_bag), "--left-topic", "/stereo/left/image_raw", "--right-topic",
                 "/stereo/right/image_raw", "--model", str(RENDER_MODEL), "--out", str(tmp_path / "out"),
                 "--out-bag", str(bag), "--sigma-px", "4"]) == 0  # fmt: skip
    ts = typestore()
    core = NodeCore(load_detector(RENDER_MODEL), ts, sigma_px=4.0)
    msgs: dict = {}
    with AnyReader([dive_bag], default_typestore=ts) as reader:
        for conn, t_ns, raw in reader.messages():
            msgs.setdefault(t_ns, {})[conn.topic] = reader.deserialize(raw, conn.msgtype)
    poses = []
    for t_ns in sorted(msgs):
        m = msgs[t_ns]
        out = core.process(t_ns, message_to_cvimage(m["/stereo/left/image_raw"], "bgr8"),
                           message_to_cvimage(m["/stereo/right/image_raw"], "bgr8"), m["/stereo/left/camera_info"],
                           m["/stereo/right/camera_info"])  # fmt: skip
        if "diver_pose" in out:
            poses.append((t_ns, out["diver_pose"].pose.pose.position))
    want = []
    with AnyReader([bag], default_typestore=ts) as reader:
        conns = [c for c in reader.connections if c.topic == "/f2f_track/diver_pose"]
        for conn, t_ns, raw in reader.messages(connections=conns):
            want.append((t_ns, reader.deserialize(raw, conn.msgtype).pose.pose.position))
    assert [t for t, _ in poses] == [t for t, _ in want] and len(poses) >= N_FRAMES // 2

    # without odometry, the twist published for the previous frame becomes the next frame's motion
    told = NodeCore(load_detector(RENDER_MODEL), ts, command_as_motion=True, sigma_px=4.0)
    commanded = 0
    for t_ns in sorted(msgs):
        m = msgs[t_ns]
        had_command = told._last_command is not None
        out = told.process(t_ns, message_to_cvimage(m["/stereo/left/image_raw"], "bgr8"),
                           message_to_cvimage(m["/stereo/right/image_raw"], "bgr8"), m["/stereo/left/camera_info"],
                           m["/stereo/right/camera_info"])  # fmt: skip
        commanded += had_command
        assert ("camera_twist" in out) == (told._last_command is not None)
    assert commanded >= N_FRAMES // 2 and told.stats["camera_motion"] == commanded
    assert told.tracker.stats["camera_motion_rejected"] == 0 and core.stats["camera_motion"] == 0
    for (_, a), (_, b) in zip(poses, want, strict=True):
        assert (a.x, a.y, a.z) == pytest.approx((b.x, b.y, b.z), abs=1e-9)
    assert core.stats["frames"] == N_FRAMES and core.rig is not None


def test_the_node_core_takes_the_detectors_cutoff_unless_told():
    from types import SimpleNamespace

    from f2f_track.ros import NodeCore

    det = SimpleNamespace(card=SimpleNamespace(pcutoff=0.2), stereo=lambda left, right: None)
    assert NodeCore(det, typestore()).tracker_config["pcutoff"] == 0.2
    assert NodeCore(det, typestore(), pcutoff=0.4, sigma_px=3.0).tracker_config == {"pcutoff": 0.4, "sigma_px": 3.0}
    assert "pcutoff" not in NodeCore(SimpleNamespace(stereo=None), typestore()).tracker_config  # keypoints from elsewhere
