"""The shipped models and the one way to open a model: each kind of card gives a detector that
satisfies the :class:`~f2f_track.detect.Detector` protocol the tracker and the applications use.

Assumptions: the models shipped in models/ (their cards name their files and checksums); images
are (H, W, 3) uint8 BGR; keypoints (6, 3) (u_px, v_px, likelihood) in KEYPOINTS order.
"""

import numpy as np
import pytest

from f2f_track.detect import DEFAULT_MODEL, MODELS_DIR, RENDER_MODEL, Detector, load_detector
from f2f_track.detect.blazepose import BlazePoseDetector
from f2f_track.detect.heatmap import KeypointDetector
from f2f_track.detect.movenet import MoveNetDetector
from f2f_track.errors import DetectorError

KINDS = {DEFAULT_MODEL: MoveNetDetector, MODELS_DIR / "blazepose_full.card.yaml": BlazePoseDetector,
         RENDER_MODEL: KeypointDetector}  # fmt: skip


@pytest.mark.parametrize("model", list(KINDS), ids=lambda p: p.name)
def test_every_kind_of_model_loads_as_a_detector_of_its_backend(model):
    det = load_detector(model)
    assert isinstance(det, KINDS[model]) and isinstance(det, Detector)
    assert 0.0 < det.card.pcutoff <= 1.0 and str(model.name).split(".")[0] in det.source
    image = np.zeros((240, 320, 3), np.uint8)
    left, right = det.stereo(image, image)
    assert left.shape == right.shape == (6, 3) and det(image).shape == (6, 3) and len(det.detect([image])) == 1
    det.reset()  # each stream starts afresh


def test_without_a_path_the_default_is_movenet_for_real_images():
    assert isinstance(load_detector(), MoveNetDetector) and DEFAULT_MODEL.name == "movenet_thunder.card.yaml"


def test_a_missing_model_and_a_card_given_alone_for_a_heatmap_network_are_refused(tmp_path):
    with pytest.raises(DetectorError, match="no such model file"):
        load_detector(tmp_path / "missing.onnx")
    card = tmp_path / "x.card.yaml"
    card.write_text((MODELS_DIR / "f2f_diver_small.card.yaml").read_text())
    with pytest.raises(DetectorError, match="read with its .onnx file"):
        load_detector(card)


def test_an_object_without_the_calls_is_not_a_detector():
    class Half:
        card, source = None, ""

        def detect(self, images):
            return []

    assert not isinstance(Half(), Detector)
