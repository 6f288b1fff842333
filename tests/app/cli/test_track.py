"""Image replay: folders, videos and ROS bags through a detector and the tracker into a log.

Assumptions: a test ONNX model whose six score maps are the mean brightness of 8x8 cells, so a
bright square in an otherwise dark image is where every keypoint is detected; 640x480 images
through the example rig; bags hold sensor_msgs/Image bgr8 with header stamps.
"""

import shutil
from pathlib import Path

import numpy as np
import pytest

onnx = pytest.importorskip("onnx")
import cv2  # noqa: E402
import yaml  # noqa: E402
from onnx import TensorProto, helper  # noqa: E402

from f2f_track.detect import card_path, load_detector  # noqa: E402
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


def test_track_command_on_folders(folders, bright_spot_detector, tmp_path, capsys):
    from f2f_track.app.cli import main

    argv = ["track", "--left", str(folders / "left"), "--right", str(folders / "right"), "--model",
            bright_spot_detector.source, "--out", str(tmp_path), "--overlays", "--rate-hz", "10",
            "--overlay-video", str(tmp_path / "overlay.avi")]  # fmt: skip
    assert main(argv) == 0
    assert f"tracked {N_FRAMES} stereo frames" in capsys.readouterr().out
    assert (
        len(read_log(tmp_path / "log.jsonl")) == N_FRAMES
        and len(list((tmp_path / "overlays").glob("*.png"))) == N_FRAMES
    )
    video = cv2.VideoCapture(str(tmp_path / "overlay.avi"))
    assert int(video.get(cv2.CAP_PROP_FRAME_COUNT)) == N_FRAMES
    assert main(["track", "--bag", str(tmp_path / "none"), "--model", bright_spot_detector.source]) == 1
    assert "--bag needs --left-topic and --right-topic" in capsys.readouterr().err


def test_track_gives_the_tracker_the_models_own_cutoff(folders, bright_spot_detector, tmp_path, monkeypatch):
    """The card's pcutoff (chosen from its likelihood-versus-error table) is the tracker's, not
    the tracker's default."""
    import f2f_track.tracker as tracker_module
    from f2f_track.app.cli import main

    made = []

    class Spy(tracker_module.Tracker):
        def __init__(self, *a, **kw):
            super().__init__(*a, **kw)
            made.append(self)

    monkeypatch.setattr(tracker_module, "Tracker", Spy)
    model = tmp_path / "model" / "spot.onnx"
    model.parent.mkdir()
    shutil.copy(bright_spot_detector.source, model)
    card = yaml.safe_load(card_path(Path(bright_spot_detector.source)).read_text())
    card_path(model).write_text(yaml.safe_dump({**card, "pcutoff": 0.3}))
    argv = ["track", "--left", str(folders / "left"), "--right", str(folders / "right"), "--model", str(model),
            "--out", str(tmp_path / "out"), "--rate-hz", "10"]  # fmt: skip
    assert main(argv) == 0
    (tracker,) = made
    assert tracker.config.noise.pcutoff == 0.3
