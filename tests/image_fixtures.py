"""Stereo images with a known answer, for the tests of image replay, image I/O and the track
command: a white square moving across a dark frame, a model that finds every keypoint on it, the
same frames as folders and as bags.

Assumptions: 640x480 images through the example rig; the model's six score maps are the mean
brightness of 8x8 cells of its 320x240 input; bags hold sensor_msgs/Image bgr8 with header stamps.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import yaml

from f2f_track.detect import card_path
from f2f_track.keypoints import KEYPOINTS

N_FRAMES = 6


def square_frames():
    """A dark image with a white 32x32 square moving right, 8 px a frame, and its centre."""
    out = []
    for j in range(N_FRAMES):
        img = np.full((480, 640, 3), 20, np.uint8)
        x0, y0 = 200 + 8 * j, 160
        img[y0 : y0 + 32, x0 : x0 + 32] = 255
        out.append((img, np.array([x0 + 16, y0 + 16], float)))
    return out


def write_bags(tmp_path, frames, skip_right=None):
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


def spot_model(folder: Path) -> Path:
    """An ONNX model (and its card) whose score maps are the mean of the red channel over 8x8
    cells of its 320x240 input."""
    import onnx
    from onnx import TensorProto, helper

    path = folder / "spot.onnx"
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
    return path


def write_folders(root: Path) -> Path:
    """The square frames as left/ and right/ folders of PNGs (the right view 40 px to the left)."""
    for view, shift in (("left", 0), ("right", -40)):
        (root / view).mkdir()
        for j, (img, _) in enumerate(square_frames()):
            cv2.imwrite(str(root / view / f"{j:04d}.png"), np.roll(img, shift, axis=1))
    return root
