"""Image replay: folders, videos and ROS bags through a detector and the tracker into a log.

Assumptions: a test ONNX model whose six score maps are the mean brightness of 8x8 cells, so a
bright square in an otherwise dark image is where every keypoint is detected; 640x480 images
through the example rig; bags hold sensor_msgs/Image bgr8 with header stamps.
"""


import numpy as np
import pytest

onnx = pytest.importorskip("onnx")
import cv2  # noqa: E402

from f2f_track.app.image_replay import track_images  # noqa: E402
from f2f_track.io.images import folder_pairs  # noqa: E402
from f2f_track.io.log import read_log  # noqa: E402
from tests.image_fixtures import N_FRAMES, square_frames, write_bags  # noqa: E402


def test_folders_detect_track_and_log(folders, bright_spot_detector, paper_rig, tmp_path):
    counts = track_images(folder_pairs(folders / "left", folders / "right", rate_hz=10.0), paper_rig,
                          bright_spot_detector, tmp_path / "log.jsonl", overlay_dir=tmp_path / "overlay")  # fmt: skip
    log = read_log(tmp_path / "log.jsonl")
    assert counts["frames"] == len(log) == N_FRAMES and log.rig == paper_rig
    np.testing.assert_allclose(log.t_s, np.arange(N_FRAMES) / 10.0)
    for j, (_, centre) in enumerate(square_frames()):
        # the cell holding the square's centre, in raw pixels: within half a 16-px cell
        assert np.abs(log.left[j, :, :2] - centre).max() <= 8.0
        assert np.abs(log.right[j, :, :2] - (centre - [40, 0])).max() <= 8.0
    assert log.images[0] == (str(folders / "left" / "0000.png"), str(folders / "right" / "0000.png"))
    assert len(list((tmp_path / "overlay").glob("*.png"))) == N_FRAMES
    drawn = cv2.imread(str(tmp_path / "overlay" / "000003.png"))
    assert drawn.shape == (480, 1280, 3)  # both views side by side
    centre = square_frames()[3][1]
    for x0 in (0, 640 - 40):  # each view's detections marked (green crosses) in its own half
        u, v = int(x0 + centre[0]), int(centre[1])
        patch = drawn[v - 8 : v + 9, u - 8 : u + 9]
        assert ((patch[..., 1] == 255) & (patch[..., 0] == 0) & (patch[..., 2] == 0)).any()


def test_bags_replay_to_the_same_log_as_folders(folders, bright_spot_detector, paper_rig, tmp_path):
    pytest.importorskip("rosbags")
    from f2f_track.ros.bag import BagPairs

    frames = [(cv2.imread(str(lp)), cv2.imread(str(rp))) for lp, rp in
              zip(sorted((folders / "left").glob("*.png")), sorted((folders / "right").glob("*.png")), strict=True)]  # fmt: skip
    track_images(folder_pairs(folders / "left", folders / "right"), paper_rig, bright_spot_detector,
                 tmp_path / "folder.jsonl")  # fmt: skip
    want = read_log(tmp_path / "folder.jsonl")
    for kind, path in write_bags(tmp_path, frames).items():
        pairs = BagPairs(path, "/stereo/left/image_raw", "/stereo/right/image_raw")
        track_images(pairs, paper_rig, bright_spot_detector, tmp_path / f"{kind}.jsonl")
        got = read_log(tmp_path / f"{kind}.jsonl")
        np.testing.assert_array_equal(got.left, want.left, err_msg=kind)  # lossless: identical detections
        np.testing.assert_array_equal(got.right, want.right, err_msg=kind)
        np.testing.assert_allclose(np.diff(got.t_s), 0.1, atol=1e-6)  # by header stamp (left), not receive time
        assert pairs.unpaired == 0


class _ScenarioDetector:
    """Hands out a simulated scenario's detections in order, as a detector would per frame."""

    source = "scenario"

    def __init__(self, scenario):
        self.sc, self.j = scenario, 0

    def stereo(self, left, right):
        j, self.j = self.j, self.j + 1
        return self.sc.left[j], self.sc.right[j]


def test_track_logs_each_estimate_with_its_ibvs_step_and_a_tum_file(paper_rig, tmp_path):
    import dataclasses

    from f2f_track.io.images import StereoFrame
    from f2f_track.io.tum import read_tum
    from f2f_track.sim.detector import DetectorModel
    from f2f_track.sim.scenarios import SCENARIOS, make_scenario
    from f2f_track.tracker import Tracker

    sc = make_scenario(dataclasses.replace(SCENARIOS["station_keeping"], duration_s=3.0), paper_rig,
                       DetectorModel(sigma_px=2.0), seed=1)  # fmt: skip
    blank = np.zeros((paper_rig.size[1], paper_rig.size[0], 3), np.uint8)
    frames = [StereoFrame(float(t), blank, blank, (f"l{j}", f"r{j}")) for j, t in enumerate(sc.t_s)]
    track_images(frames, paper_rig, _ScenarioDetector(sc), tmp_path / "log.jsonl", Tracker(paper_rig, sigma_px=2.0),
                 tum_path=tmp_path / "tracker.tum")  # fmt: skip
    log = read_log(tmp_path / "log.jsonl")
    again = Tracker(paper_rig, sigma_px=2.0)  # the same frames, the same estimates
    n = 0
    for j in range(len(log)):
        est = again.update(sc.t_s[j], sc.left[j], sc.right[j])
        got, cmd = log.estimates[j], log.commands[j]
        if est is None:
            assert got is None
            continue
        n += 1
        assert got.status == est.status and got.flags == est.flags
        np.testing.assert_allclose(got.body2cam, est.body2cam, atol=1e-8)
        np.testing.assert_allclose(got.covariance, est.covariance, rtol=1e-9)
        np.testing.assert_allclose(got.setpoint_px, est.setpoint_px, atol=1e-8)
        np.testing.assert_allclose(cmd.twist, again.ibvs(est).twist, atol=1e-8)
    assert n > 0.8 * len(log)
    t, T = read_tum(tmp_path / "tracker.tum")
    assert len(t) == n and np.allclose(T[-1], log.estimates[-1].body2cam, atol=1e-4)
    # the log round-trips, estimates included
    from f2f_track.io.log import write_log

    write_log(tmp_path / "again.jsonl", log)
    back = read_log(tmp_path / "again.jsonl")
    np.testing.assert_allclose(back.estimates[-1].depth_m, log.estimates[-1].depth_m)
    np.testing.assert_allclose(back.commands[-1].error, log.commands[-1].error)
