"""Image replay: folders, videos and ROS bags through a detector and the tracker into a log.

Assumptions: a test ONNX model whose six score maps are the mean brightness of 8x8 cells, so a
bright square in an otherwise dark image is where every keypoint is detected; 640x480 images
through the example rig; bags hold sensor_msgs/Image bgr8 with header stamps.
"""


import numpy as np
import pytest

onnx = pytest.importorskip("onnx")
import cv2  # noqa: E402
import yaml  # noqa: E402
from onnx import TensorProto, helper  # noqa: E402

from f2f_track.app.image_replay import track_images  # noqa: E402
from f2f_track.detect import card_path, load_detector  # noqa: E402
from f2f_track.errors import ImageError  # noqa: E402
from f2f_track.io.images import folder_pairs, video_pairs  # noqa: E402
from f2f_track.io.log import read_log  # noqa: E402
from f2f_track.keypoints import KEYPOINTS  # noqa: E402

N_FRAMES = 6


@pytest.fixture(scope="module")
def bright_spot_detector(tmp_path_factory):
    """Score maps = the mean of the red channel over 8x8 cells of the 320x240 input."""
    path = tmp_path_factory.mktemp("model") / "spot.onnx"
    inp = helper.make_tensor_value_info("image", TensorProto.FLOAT, ["B", 3, 240, 320])
    nodes = [helper.make_node("Slice", ["image", "s0", "s1", "ax"], ["red"]),
             helper.make_node("AveragePool", ["red"], ["pooled"], kernel_shape=[8, 8], strides=[8, 8]),
             helper.make_node("Concat", ["pooled"] * 6, ["scores"], axis=1)]  # fmt: skip
    inits = [helper.make_tensor("s0", TensorProto.INT64, [1], [0]), helper.make_tensor("s1", TensorProto.INT64, [1], [1]),
             helper.make_tensor("ax", TensorProto.INT64, [1], [1])]  # fmt: skip
    graph = helper.make_graph(nodes, "spot", [inp], [helper.make_tensor_value_info("scores", TensorProto.FLOAT, None)],
                              initializer=inits)  # fmt: skip
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 17)])
    model.ir_version = 8
    onnx.save(model, str(path))
    card = {"input_size": [320, 240], "input_layout": "NCHW", "channel_order": "RGB", "mean": [0, 0, 0],
            "std": [1, 1, 1], "output_layout": "pytorch", "stride": 8, "bodyparts": list(KEYPOINTS),
            "scores_output": "scores"}  # fmt: skip
    card_path(path).write_text(yaml.safe_dump(card))
    return load_detector(path)


def _frames():
    """A dark image with a white 32x32 square moving right, 8 px a frame, and its centre."""
    out = []
    for j in range(N_FRAMES):
        img = np.full((480, 640, 3), 20, np.uint8)
        x0, y0 = 200 + 8 * j, 160
        img[y0 : y0 + 32, x0 : x0 + 32] = 255
        out.append((img, np.array([x0 + 16, y0 + 16], float)))
    return out


@pytest.fixture(scope="module")
def folders(tmp_path_factory):
    root = tmp_path_factory.mktemp("images")
    for view, shift in (("left", 0), ("right", -40)):
        (root / view).mkdir()
        for j, (img, _) in enumerate(_frames()):
            cv2.imwrite(str(root / view / f"{j:04d}.png"), np.roll(img, shift, axis=1))
    return root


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


def _write_bags(tmp_path, frames, skip_right=None):
    from rosbags.rosbag1 import Writer as Writer1
    from rosbags.rosbag2 import StoragePlugin
    from rosbags.rosbag2 import Writer as Writer2
    from rosbags.typesys import Stores, get_typestore

    paths = {}
    for kind in ("sqlite3", "mcap", "ros1"):
        ts = get_typestore(Stores.ROS1_NOETIC if kind == "ros1" else Stores.ROS2_HUMBLE)
        Image, Header, Time = (ts.types[n] for n in ("sensor_msgs/msg/Image", "std_msgs/msg/Header",
                                                     "builtin_interfaces/msg/Time"))  # fmt: skip
        path = tmp_path / (f"stereo_{kind}.bag" if kind == "ros1" else f"stereo_{kind}")
        writer = (Writer1(path) if kind == "ros1" else
                  Writer2(path, version=9, storage_plugin=StoragePlugin.MCAP if kind == "mcap" else StoragePlugin.SQLITE3))  # fmt: skip
        with writer:
            conns = {
                v: writer.add_connection(f"/stereo/{v}/image_raw", Image.__msgtype__, typestore=ts)
                for v in ("left", "right")
            }
            for j, (left, right) in enumerate(frames):
                stamp_ns = 1_700_000_000_000_000_000 + j * 100_000_000
                for view, img in (("right", right), ("left", left)):  # receive order differs from the stamps'
                    if view == "right" and j == skip_right:
                        continue
                    sec, nsec = divmod(stamp_ns + (2_000_000 if view == "right" else 0), 1_000_000_000)
                    head = (Header(seq=j, stamp=Time(sec=sec, nanosec=nsec), frame_id=view) if kind == "ros1"
                            else Header(stamp=Time(sec=sec, nanosec=nsec), frame_id=view))  # fmt: skip
                    msg = Image(header=head, height=480, width=640, encoding="bgr8", is_bigendian=0, step=640 * 3,
                                data=img.reshape(-1))  # fmt: skip
                    data = (
                        ts.serialize_ros1(msg, Image.__msgtype__)
                        if kind == "ros1"
                        else ts.serialize_cdr(msg, Image.__msgtype__)
                    )
                    writer.write(conns[view], stamp_ns + j, data)
        paths[kind] = path
    return paths


def test_unpaired_and_missing_topics(folders, tmp_path):
    pytest.importorskip("rosbags")
    from f2f_track.ros.bag import BagPairs

    frames = [(img, img) for img, _ in _frames()]
    paths = _write_bags(tmp_path, frames, skip_right=2)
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
