"""The BlazePose pipeline: anchors, decoding, alignment, the card's checks, and real photos."""

from __future__ import annotations

import math
import shutil

import cv2
import numpy as np
import pytest

from f2f_track.detect import MODELS_DIR, RENDER_MODEL, load_detector
from f2f_track.detect.blazepose import (
    DETECTOR_SIZE,
    N_ANCHORS,
    BlazePoseDetector,
    Roi,
    decode_detections,
    ssd_anchors,
)
from f2f_track.errors import DetectorError

BLAZEPOSE = MODELS_DIR / "blazepose_full.card.yaml"


@pytest.fixture(scope="module")
def blazepose() -> BlazePoseDetector:
    return load_detector(BLAZEPOSE)


def test_the_anchors_are_mediapipes_layout():
    a = ssd_anchors()
    assert a.shape == (N_ANCHORS, 2)
    # stride 8: 28 x 28 cells, two anchors each, row-major from the top-left cell's centre
    assert np.allclose(a[0], [0.5 / 28, 0.5 / 28]) and np.allclose(a[1], a[0]) and np.allclose(a[2], [1.5 / 28, 0.5 / 28])
    assert np.allclose(a[1568], [0.5 / 14, 0.5 / 14])  # stride 16 starts after 28*28*2
    assert np.allclose(a[1568 + 392 : 1568 + 392 + 6], [0.5 / 7, 0.5 / 7])  # three stride-32 layers share a map


def test_decoding_places_a_box_and_its_keypoints_at_their_anchor():
    boxes = np.zeros((N_ANCHORS, 12))
    scores = np.full(N_ANCHORS, -10.0)
    k = 1568 + 2 * (14 * 5 + 3)  # stride 16, cell (row 5, col 3)
    boxes[k, :4] = [2.0, -3.0, 50.0, 80.0]  # offsets in input pixels; w, h
    boxes[k, 4:6] = [10.0, 20.0]
    scores[k] = 3.0
    scores[k + 1] = 2.0  # the same place: suppressed into the first, weighted by score
    boxes[k + 1] = boxes[k]
    (score, box, kps), *rest = decode_detections(boxes, scores)
    assert not rest
    assert score == pytest.approx(1 / (1 + math.exp(-3.0)))
    cx, cy = (3 + 0.5) / 14, (5 + 0.5) / 14
    assert np.allclose(box, [cx + 2 / DETECTOR_SIZE, cy - 3 / DETECTOR_SIZE, 50 / DETECTOR_SIZE, 80 / DETECTOR_SIZE])
    assert np.allclose(kps[0], [cx + 10 / DETECTOR_SIZE, cy + 20 / DETECTOR_SIZE])


def test_blazepose_is_shipped_beside_the_default(blazepose):
    assert isinstance(blazepose, BlazePoseDetector) and blazepose.card.name == "blazepose_full"


def test_a_model_file_that_is_not_the_cards_is_refused(tmp_path):
    for f in MODELS_DIR.glob("blazepose*"):
        shutil.copy(f, tmp_path / f.name)
    shutil.copy(tmp_path / "blazepose_detector.onnx", tmp_path / "blazepose_landmarks_full.onnx")
    with pytest.raises(DetectorError, match="sha256 .* not the card's"):
        load_detector(tmp_path / BLAZEPOSE.name)
    (tmp_path / "blazepose_landmarks_full.onnx").unlink()
    with pytest.raises(DetectorError, match="blazepose_landmarks_full.onnx is missing"):
        load_detector(tmp_path / BLAZEPOSE.name)


def test_a_malformed_card_names_its_field(tmp_path):
    text = BLAZEPOSE.read_text()
    for old, new, field in (("pcutoff: 0.5", "pcutoff: 7", "pcutoff"),
                            ("pcutoff: 0.5", "pcutoff: 0", r"'pcutoff' = 0, expected a number in \(0, 1\]"),
                            ("detector: blazepose_detector.onnx", "detector: ../x.onnx", "detector"),
                            ("kind: blazepose", "kind: blazepose\nlayers: 3", "unknown card fields")):  # fmt: skip
        card = tmp_path / "m.card.yaml"
        card.write_text(text.replace(old, new))
        with pytest.raises(DetectorError, match=field):
            load_detector(card)


def test_images_too_small_for_the_roi_are_refused(blazepose):
    with pytest.raises(DetectorError, match="too small"):
        blazepose(np.zeros((8, 200, 3), np.uint8))
    with pytest.raises(DetectorError, match="uint8"):
        blazepose(np.zeros((200, 200, 3), np.float32))


def test_no_person_in_a_blank_image_is_nan_not_a_guess(blazepose):
    kp = blazepose(np.full((240, 320, 3), 90, np.uint8))
    assert kp.shape == (6, 3) and np.isnan(kp).all()


def test_blazepose_beats_the_render_model_on_real_photos(blazepose, people_dev):
    from f2f_track.app.detector_eval import detect_people, score

    people = people_dev
    mine = score(detect_people(blazepose, people), blazepose.card.pcutoff)
    render = load_detector(RENDER_MODEL)
    theirs = score(detect_people(render, people), render.card.pcutoff)
    assert mine.people == 28  # the 28 with both shoulders and hips labelled (SOURCE.md)
    assert mine.pck > 0.41 > 0.1 > theirs.pck  # 0.41: BlazePose on plain box crops
    # likelihood means something: the confident keypoints are the right ones more often
    table = [row for row in mine.likelihood_table if row[2] >= 3]
    assert table[-1][3] > table[0][3]


def test_stereo_tracks_each_views_roi(blazepose, people_dev):
    people = people_dev
    p = next(q for q in people if "ochuman" in str(q.image))
    im = cv2.imread(str(p.image))
    blazepose.reset()
    before = dict(blazepose.stats)
    for _ in range(3):
        left, right = blazepose.stereo(im, im)
    assert np.allclose(left, right)
    assert blazepose.stats["detections"] - before["detections"] == 2  # once per view, then the ROI is followed
    assert blazepose.stats["tracked"] - before["tracked"] == 4
    assert isinstance(blazepose._rois[0], Roi)
    torso = p.torso_px
    assert np.nanmax(np.linalg.norm(left[2:, :2] - p.truth_px[2:], axis=1)) < 0.3 * torso


class _FakeSession:
    """An onnxruntime-like session: fixed input shape, outputs from a callable."""

    def __init__(self, shape, outputs, run):
        from types import SimpleNamespace

        self._in = [SimpleNamespace(name="input_1", shape=list(shape))]
        self._out = [SimpleNamespace(name=n, shape=list(s)) for n, s in outputs]
        self._run = run

    def get_inputs(self):
        return self._in

    def get_outputs(self):
        return self._out

    def run(self, names, feed):
        return self._run(feed)


def test_the_landmarks_move_on_to_the_next_roi_when_no_person_is_there(blazepose):
    presence = iter([0.1, 0.9, 0.95])
    lmk = _FakeSession((1, 256, 256, 3), [("Identity", (1, 195)), ("Identity_1", (1, 1))],
                       lambda feed: [np.zeros((1, 195), np.float32), np.array([[next(presence)]], np.float32)])
    det = BlazePoseDetector(blazepose._det, lmk, blazepose.card)
    image = np.zeros((300, 300, 3), np.uint8)
    rois = [Roi(150, 150, 40, 0.0), Roi(150, 150, 200, 0.0), Roi(10, 10, 50, 0.0)]
    kp, nxt = det.first_present(image, rois)
    assert np.isfinite(kp).all() and kp[0, 2] == pytest.approx(0.9 * 0.5)  # the second: presence x sigmoid(0)
    assert next(presence) == 0.95  # the third was never tried
    presence = iter([0.1] * 5)
    kp, nxt = det.first_present(image, rois)
    assert np.isnan(kp).all() and nxt is None
