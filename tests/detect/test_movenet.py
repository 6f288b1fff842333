"""MoveNet, the default model for real images: the card's checks, regions of interest, the
search of a whole image, streams, and real photos."""

from __future__ import annotations

import math
import shutil

import cv2
import numpy as np
import pytest

from f2f_track.detect import DEFAULT_MODEL, MODELS_DIR, RENDER_MODEL, load_detector
from f2f_track.detect.movenet import MoveNetDetector, region_of
from f2f_track.detect.regions import Roi
from f2f_track.errors import DetectorError


@pytest.fixture(scope="module")
def movenet() -> MoveNetDetector:
    return load_detector()


def _k17(points: dict, score: float = 0.9) -> np.ndarray:
    k = np.zeros((17, 3))
    for index, uv in points.items():
        k[index] = (*uv, score)
    return k


def test_the_default_model_is_movenet_and_every_shipped_model_fits_30_mb(movenet):
    assert isinstance(movenet, MoveNetDetector) and DEFAULT_MODEL.name == "movenet_thunder.card.yaml"
    assert RENDER_MODEL.is_file()
    assert sum(p.stat().st_size for p in MODELS_DIR.glob("*.onnx")) <= 30e6


def test_an_upright_torso_gives_an_unturned_region_about_the_hips():
    # shoulders at v = 100, hips at v = 200, 40 px apart; MoveNet's rule: half side = 1.9 x torso reach
    k = _k17({5: (280, 100), 6: (320, 100), 11: (285, 200), 12: (315, 200)})
    roi = region_of(k, 0.2)
    assert roi.rotation == pytest.approx(0.0) and (roi.cx, roi.cy) == pytest.approx((300, 200))
    assert roi.side == pytest.approx(2 * 1.9 * 100)
    lying = region_of(_k17({5: (400, 190), 6: (400, 210), 11: (300, 190), 12: (300, 210)}), 0.2)
    assert lying.rotation == pytest.approx(math.pi / 2)  # head to the image's right: the crop turned with it
    assert region_of(_k17({5: (280, 100), 6: (320, 100)}), 0.2) is None  # no hip: no torso


def test_a_model_file_that_is_not_the_cards_is_refused(tmp_path):
    shutil.copy(DEFAULT_MODEL, tmp_path / DEFAULT_MODEL.name)
    shutil.copy(RENDER_MODEL, tmp_path / "movenet_thunder.onnx")
    with pytest.raises(DetectorError, match="sha256 .* not the card's"):
        load_detector(tmp_path / DEFAULT_MODEL.name)
    (tmp_path / "movenet_thunder.onnx").unlink()
    with pytest.raises(DetectorError, match="movenet_thunder.onnx is missing"):
        load_detector(tmp_path / DEFAULT_MODEL.name)


def test_a_model_of_another_shape_under_a_movenet_card_is_refused(tmp_path):
    from f2f_track.detect.cards import sha256_file

    shutil.copy(RENDER_MODEL, tmp_path / "other.onnx")
    text = DEFAULT_MODEL.read_text().replace("model: movenet_thunder.onnx", "model: other.onnx")
    text = text.replace(load_detector().card.model_sha256, sha256_file(tmp_path / "other.onnx"))
    (tmp_path / "m.card.yaml").write_text(text)
    with pytest.raises(DetectorError, match=r"the model's input is .* expected int32 \(1, 256, 256, 3\)"):
        load_detector(tmp_path / "m.card.yaml")


def test_a_malformed_card_names_its_field(tmp_path):
    text = DEFAULT_MODEL.read_text()
    for old, new, field in (("pcutoff: 0.2", "pcutoff: 7", "pcutoff"),
                            ("pcutoff: 0.2", "pcutoff: 0", r"'pcutoff' = 0, expected a number in \(0, 1\]"),
                            ("model: movenet_thunder.onnx", "model: ../x.onnx", "'model'"),
                            ("model_sha256: 3a", "model_sha256: zz", "model_sha256"),
                            ("kind: movenet", "kind: movenet\nlayers: 3", "unknown card fields")):  # fmt: skip
        assert old in text
        card = tmp_path / "m.card.yaml"
        card.write_text(text.replace(old, new))
        with pytest.raises(DetectorError, match=field):
            load_detector(card)


def test_images_too_small_or_not_bgr_bytes_are_refused(movenet):
    with pytest.raises(DetectorError, match="too small"):
        movenet(np.zeros((8, 200, 3), np.uint8))
    with pytest.raises(DetectorError, match="uint8"):
        movenet(np.zeros((200, 200, 3), np.float32))
    with pytest.raises(DetectorError, match="differ in size"):
        movenet.stereo(np.zeros((200, 200, 3), np.uint8), np.zeros((100, 200, 3), np.uint8))


def test_a_model_that_outputs_nan_finds_no_one_and_raises_nothing(movenet):
    from types import SimpleNamespace

    class NanSession:
        def get_inputs(self):
            return [SimpleNamespace(name="input:0", shape=[1, 256, 256, 3], type="tensor(int32)")]

        def get_outputs(self):
            return [SimpleNamespace(name="Identity:0", shape=[1, 1, 17, 3])]

        def run(self, names, feed):
            return [np.full((1, 1, 17, 3), np.nan, np.float32)]

    broken = MoveNetDetector(NanSession(), movenet.card)
    kp = broken(np.full((240, 320, 3), 90, np.uint8))
    assert np.isnan(kp).all() and broken.stats["searches"] == 1
    left, right = broken.stereo(np.zeros((240, 320, 3), np.uint8), np.zeros((240, 320, 3), np.uint8))
    assert np.isnan(left).all() and np.isnan(right).all() and broken._rois == {0: None, 1: None}


def test_no_person_in_a_blank_image_is_nan_not_a_guess(movenet):
    kp = movenet(np.full((240, 320, 3), 90, np.uint8))
    assert kp.shape == (6, 3) and np.isnan(kp).all()


def _one_person(people_dev):
    p = next(q for q in people_dev if "ochuman" in str(q.image) and np.isfinite(q.truth_px[2:]).all())
    im = cv2.imread(str(p.image))
    x0, y0 = np.floor(np.nanmin(p.truth_px, axis=0) - p.torso_px).astype(int).clip(0)
    x1, y1 = np.ceil(np.nanmax(p.truth_px, axis=0) + p.torso_px).astype(int)
    return np.ascontiguousarray(im[y0:y1, x0:x1]), p.truth_px - (x0, y0), p.torso_px


def test_a_person_upside_down_is_found_and_mapped_back(movenet, people_dev):
    crop, truth, torso = _one_person(people_dev)
    upright = movenet(crop)
    assert np.nanmax(np.linalg.norm(upright[2:, :2] - truth[2:], axis=1)) < 0.3 * torso
    h, w = crop.shape[:2]
    turned = np.ascontiguousarray(crop[::-1, ::-1])  # a half turn: (u, v) -> (w - 1 - u, h - 1 - v)
    before = movenet.stats["searches"]
    kp = movenet(turned)
    assert movenet.stats["searches"] == before + 1
    back = np.column_stack([w - 1 - kp[:, 0], h - 1 - kp[:, 1]])
    assert np.nanmax(np.linalg.norm(back[2:] - truth[2:], axis=1)) < 0.3 * torso


def test_stereo_follows_each_views_region(movenet, people_dev):
    crop, truth, torso = _one_person(people_dev)
    movenet.reset()
    before = dict(movenet.stats)
    for _ in range(3):
        left, right = movenet.stereo(crop, crop)
    assert np.allclose(left, right)
    assert movenet.stats["searches"] - before["searches"] == 2  # once per view, then the region is followed
    assert movenet.stats["tracked"] - before["tracked"] == 4
    assert isinstance(movenet._rois[0], Roi)
    assert np.nanmax(np.linalg.norm(left[2:, :2] - truth[2:], axis=1)) < 0.3 * torso


def test_movenet_beats_blazepose_and_the_render_model_on_real_photos(movenet, people_dev):
    from f2f_track.app.detector_eval import detect_people, score

    mine = score(detect_people(movenet, people_dev), movenet.card.pcutoff)
    blaze = load_detector(MODELS_DIR / "blazepose_full.card.yaml")
    theirs = score(detect_people(blaze, people_dev), blaze.card.pcutoff)
    assert mine.people == theirs.people == 28  # the 28 with both shoulders and hips labelled (SOURCE.md)
    assert mine.pck > theirs.pck > 0.41  # 0.41: BlazePose on plain box crops
    assert mine.swap_rate < theirs.swap_rate  # MoveNet was trained on people seen from behind too
    # likelihood means something: the confident keypoints are the right ones more often
    table = [row for row in mine.likelihood_table if row[2] >= 3]
    assert table[-1][3] > table[0][3]


def test_the_two_views_side_by_side_give_the_keypoints_of_one_after_the_other():
    import dataclasses

    from f2f_track.app.cli.common import resolve_rig as _load_rig
    from f2f_track.sim.detector import DetectorModel
    from f2f_track.sim.scenarios import SCENARIOS, make_scenario
    from f2f_track.sim.scenes import scenario_frames

    rig = _load_rig(None)
    sc = make_scenario(dataclasses.replace(SCENARIOS["side_on"], duration_s=0.4), rig, DetectorModel(), seed=0)
    frames = list(scenario_frames(sc, seed=0))
    side_by_side = load_detector()
    in_turn = MoveNetDetector.from_card(side_by_side.card, MODELS_DIR, "in turn", threads=2)
    in_turn._views = None  # one view after the other, on the two-thread session
    for f in frames:
        a, b = side_by_side.stereo(f.left, f.right), in_turn.stereo(f.left, f.right)
        assert np.allclose(np.nan_to_num(a, nan=-1.0), np.nan_to_num(b, nan=-1.0), atol=1e-3)
    assert side_by_side._views is not None and in_turn._views is None
    assert side_by_side._views[0].session is side_by_side._views[1].session is not side_by_side.session
    assert side_by_side.stats == in_turn.stats and sum(side_by_side.stats.values()) == 2 * len(frames)
    assert {k: v is None for k, v in side_by_side._rois.items()} == {k: v is None for k, v in in_turn._rois.items()}


def test_a_bad_right_view_is_the_detectors_error_and_the_stream_goes_on(movenet):
    ok = np.full((240, 320, 3), 90, np.uint8)
    with pytest.raises(DetectorError, match="image 1"):
        movenet.stereo(ok, np.zeros((240, 320), np.uint8))
    with pytest.raises(DetectorError, match="image 0"):
        movenet.stereo(np.zeros((240, 320), np.uint8), ok)
    left, right = movenet.stereo(ok, ok)
    assert np.isnan(left).all() and np.isnan(right).all()


def test_four_threads_give_two_views_of_two_threads_each_and_no_deeper():
    det = MoveNetDetector.from_card(load_detector().card, MODELS_DIR, "four", threads=4)
    assert det._views is not None and all(v._views is None for v in det._views)
    single = MoveNetDetector.from_card(det.card, MODELS_DIR, "one", threads=1)
    assert single._views is None  # nothing to halve: the views take turns


@pytest.mark.skipif(not hasattr(__import__("os"), "fork"), reason="needs os.fork")
def test_a_stream_goes_on_in_a_forked_child(movenet):
    """The side-by-side views' worker thread does not survive a fork; the child makes its own
    (it waited forever on the parent's)."""
    import os
    import signal

    im = np.full((240, 320, 3), 90, np.uint8)
    movenet.stereo(im, im)  # the parent's worker thread exists
    pid = os.fork()
    if pid == 0:  # the child: exit 0 if the stream goes on, killed by the alarm if it waits
        signal.alarm(30)
        try:
            left, right = movenet.stereo(im, im)
            os._exit(0 if np.isnan(left).all() and np.isnan(right).all() else 1)
        except BaseException:
            os._exit(2)
    _, status = os.waitpid(pid, 0)
    assert os.WIFEXITED(status) and os.WEXITSTATUS(status) == 0, status
