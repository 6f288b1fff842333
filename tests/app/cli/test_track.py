"""Image replay: folders, videos and ROS bags through a detector and the tracker into a log.

Assumptions: a test ONNX model whose six score maps are the mean brightness of 8x8 cells, so a
bright square in an otherwise dark image is where every keypoint is detected; 640x480 images
through the example rig; bags hold sensor_msgs/Image bgr8 with header stamps.
"""

import shutil
from pathlib import Path

import pytest

onnx = pytest.importorskip("onnx")
import cv2  # noqa: E402
import yaml  # noqa: E402

from f2f_track.detect import card_path  # noqa: E402
from f2f_track.io.log import read_log  # noqa: E402
from tests.image_fixtures import N_FRAMES  # noqa: E402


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
