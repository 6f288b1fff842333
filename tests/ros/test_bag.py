"""ROS 2 without ROS: the rig from a bag's camera_info, results written as a rosbag2 (MCAP) of
standard messages, read back with rosbags' types and compared with the JSON log."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("rosbags")

from f2f_track.io.log import read_log
from f2f_track.ros import ros_pose_covariance

from .conftest import N_FRAMES


def test_the_rig_comes_from_the_bags_camera_info(dive_bag, paper_rig):
    from f2f_track.ros.bag import rig_from_bag

    rig = rig_from_bag(dive_bag, "/stereo/left/camera_info", "/stereo/right/camera_info")
    np.testing.assert_allclose(rig.left.K, paper_rig.left.K)
    np.testing.assert_allclose(rig.R, paper_rig.R, atol=1e-9)
    np.testing.assert_allclose(rig.T, paper_rig.T, atol=1e-9)


def test_track_bag_writes_standard_messages_equal_to_the_json(dive_bag, tmp_path, capsys):

    from f2f_track.app.cli import main
    from f2f_track.detect import RENDER_MODEL
    from f2f_track.ros.bag import read_bag_messages

    out, bag = tmp_path / "out", tmp_path / "results"
    argv = ["track", "--bag", str(dive_bag), "--left-topic", "/stereo/left/image_raw", "--right-topic",
            "/stereo/right/image_raw", "--model", str(RENDER_MODEL), "--out", str(out), "--out-bag", str(bag),
            "--sigma-px", "4"]  # fmt: skip
    assert main(argv) == 0, capsys.readouterr().err
    log = read_log(out / "log.jsonl")
    by_t = list(zip(log.t_s, log.estimates, log.commands, strict=True))

    class _Near(dict):  # the log's seconds hold a bag stamp to a quarter of a microsecond
        def __getitem__(self, t_ns):
            t, e, c = min(by_t, key=lambda r: abs(r[0] - t_ns / 1e9))
            assert abs(t - t_ns / 1e9) < 1e-6
            return e, c

    ests = _Near()
    n_est = sum(e is not None and e.status != "lost" for e in log.estimates)
    assert n_est >= N_FRAMES // 2
    types, got = read_bag_messages(bag)
    assert types["/f2f_track/diver_pose"] == "geometry_msgs/msg/PoseWithCovarianceStamped"
    assert types["/f2f_track/camera_twist"] == types["/f2f_track/vehicle_twist"] == "geometry_msgs/msg/TwistStamped"
    assert types["/tf"] == "tf2_msgs/msg/TFMessage" and types["/f2f_track/status"] == "diagnostic_msgs/msg/DiagnosticArray"
    assert types["/f2f_track/keypoints"] == "visualization_msgs/msg/MarkerArray"
    assert len(got["/f2f_track/status"]) == len(log) and len(got["/f2f_track/diver_pose"]) == n_est
    assert len(got["/tf"]) == n_est and len(got["/f2f_track/keypoints"]) == n_est
    for t_ns, msg in got["/f2f_track/diver_pose"]:
        est, cmd = ests[t_ns]
        p = msg.pose.pose.position
        np.testing.assert_allclose([p.x, p.y, p.z], est.body2cam[:3, 3], atol=1e-8)
        q = msg.pose.pose.orientation
        import gtsam

        R = gtsam.Rot3.Quaternion(q.w, q.x, q.y, q.z).matrix()
        np.testing.assert_allclose(R, est.body2cam[:3, :3], atol=1e-6)
        np.testing.assert_allclose(msg.pose.covariance.reshape(6, 6), ros_pose_covariance(est.body2cam, est.covariance),
                                   rtol=1e-6, atol=1e-15)  # fmt: skip
        assert msg.header.frame_id == "camera_left_optical"
    for t_ns, msg in got["/f2f_track/camera_twist"]:
        _, cmd = ests[t_ns]
        tw = msg.twist
        np.testing.assert_allclose([tw.linear.x, tw.linear.y, tw.linear.z, tw.angular.x, tw.angular.y, tw.angular.z],
                                   cmd.twist, atol=1e-8)  # fmt: skip
    levels = {m.status[0].message: m.status[0].level for _, m in got["/f2f_track/status"]}
    assert levels.get("tracking") == 0 and levels.get("no estimate", 3) == 3
    assert "diver_pose" in capsys.readouterr().out
