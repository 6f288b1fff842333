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
from f2f_track.errors import ImageError  # noqa: E402
from f2f_track.io.images import folder_pairs, video_pairs  # noqa: E402
from f2f_track.io.log import read_log  # noqa: E402
from tests.image_fixtures import N_FRAMES, square_frames, write_bags  # noqa: E402


def test_videos_pair_frame_by_frame(folders, bright_spot_detector, paper_rig, tmp_path):
    for view in ("left", "right"):
        w = cv2.VideoWriter(str(tmp_path / f"{view}.avi"), cv2.VideoWriter_fourcc(*"MJPG"), 10.0, (640, 480))
        for p in sorted((folders / view).glob("*.png")):
            w.write(cv2.imread(str(p)))
        w.release()
    track_images(video_pairs(tmp_path / "left.avi", tmp_path / "right.avi"), paper_rig, bright_spot_detector,
                 tmp_path / "video.jsonl")  # fmt: skip
    track_images(folder_pairs(folders / "left", folders / "right", rate_hz=10.0), paper_rig, bright_spot_detector,
                 tmp_path / "folder.jsonl")  # fmt: skip
    video, folder = read_log(tmp_path / "video.jsonl"), read_log(tmp_path / "folder.jsonl")
    np.testing.assert_allclose(video.t_s, folder.t_s)
    np.testing.assert_allclose(video.left[..., :2], folder.left[..., :2], atol=2.0)  # MJPG is lossy


def test_unpaired_and_missing_topics(folders, tmp_path):
    pytest.importorskip("rosbags")
    from f2f_track.ros.bag import BagPairs

    frames = [(img, img) for img, _ in square_frames()]
    paths = write_bags(tmp_path, frames, skip_right=2)
    pairs = BagPairs(paths["mcap"], "/stereo/left/image_raw", "/stereo/right/image_raw")
    assert len(list(pairs)) == N_FRAMES - 1 and pairs.unpaired == 1
    with pytest.raises(ImageError, match="no topic '/cam/left'"):
        list(BagPairs(paths["sqlite3"], "/cam/left", "/stereo/right/image_raw"))
    with pytest.raises(ImageError, match="cannot open as a ROS bag"):
        list(BagPairs(tmp_path / "nothing.bag", "/a", "/b"))


def test_bad_images_are_named(folders, bright_spot_detector, paper_rig, tmp_path):
    small = tmp_path / "small"
    small.mkdir()
    for j in range(2):
        cv2.imwrite(str(small / f"{j}.png"), np.zeros((240, 320, 3), np.uint8))
    with pytest.raises(ImageError, match=r"0.png: image size 320x240 does not match the rig's 640x480"):
        track_images(folder_pairs(small, small), paper_rig, bright_spot_detector, tmp_path / "x.jsonl")
    (small / "2.png").write_bytes(b"not a png")
    with pytest.raises(ImageError, match=r"2.png: cannot read as an image"):
        list(folder_pairs(small, small))
    good = (small / "0.png").read_bytes()
    (small / "2.png").write_bytes(good[: len(good) // 2])  # a PNG cut short: OpenCV would decode it grey
    with pytest.raises(ImageError, match=r"2.png: truncated \(no end-of-image marker\)"):
        list(folder_pairs(small, small))
    ok, jpg = cv2.imencode(".jpg", np.full((48, 64, 3), 200, np.uint8))
    (small / "2.png").unlink()
    (small / "3.jpg").write_bytes(jpg.tobytes()[:-300])
    (small / "2.jpg").write_bytes(jpg.tobytes())
    with pytest.raises(ImageError, match=r"3.jpg: truncated"):
        list(folder_pairs(small, small))
    with pytest.raises(ImageError, match="cannot open as a video"):
        list(video_pairs(tmp_path / "none.mp4", tmp_path / "none.mp4"))
