"""The ONNX keypoint detector: decoding of known score maps, both DeepLabCut layouts, with and
without location refinement, letterboxing, bodypart maps, and unusable models, cards and images.

Assumptions: models are built here with onnx.helper and output constant score maps chosen per
batch element (so both views of a frame decode differently); decoding follows DeepLabCut
(../shared/FORMATS.md): x = col * stride + stride / 2 + dx, likelihood = score at the argmax.
"""

import subprocess
import sys

import numpy as np
import pytest
import yaml

onnx = pytest.importorskip("onnx")
pytest.importorskip("onnxruntime")
from onnx import TensorProto, helper, numpy_helper  # noqa: E402

from f2f_track.detect import ModelCard, card_path, decode, load_detector  # noqa: E402
from f2f_track.errors import DetectorError  # noqa: E402
from f2f_track.keypoints import KEYPOINTS  # noqa: E402

from ..conftest import REPO  # noqa: E402

STRIDE = 8


def _write_model(path, scores, locref=None, input_shape=("B", 3, 240, 320), batch_fixed=False):
    """A model whose outputs are ``scores[b]`` (and ``locref[b]``) for batch element b."""
    shape = [1 if batch_fixed else "B", *input_shape[1:]]
    inp = helper.make_tensor_value_info("image", TensorProto.FLOAT, shape)
    consts = [numpy_helper.from_array(np.asarray(scores, np.float32), "scores_const"),
              numpy_helper.from_array(np.array(0, np.int64), "zero"),
              numpy_helper.from_array(np.array(1, np.int64), "one"),
              numpy_helper.from_array(np.array([0], np.int64), "axis0")]  # fmt: skip
    nodes = [helper.make_node("Shape", ["image"], ["shape"]),
             helper.make_node("Gather", ["shape", "zero"], ["batch"], axis=0),
             helper.make_node("Range", ["zero", "batch", "one"], ["idx"]),
             helper.make_node("Gather", ["scores_const", "idx"], ["scores"], axis=0)]  # fmt: skip
    outputs = [helper.make_tensor_value_info("scores", TensorProto.FLOAT, None)]
    if locref is not None:
        consts.append(numpy_helper.from_array(np.asarray(locref, np.float32), "locref_const"))
        nodes.append(helper.make_node("Gather", ["locref_const", "idx"], ["locref"], axis=0))
        outputs.append(helper.make_tensor_value_info("locref", TensorProto.FLOAT, None))
    graph = helper.make_graph(nodes, "known_maps", [inp], outputs, initializer=consts)
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 17)])
    model.ir_version = 8
    onnx.save(model, str(path))
    return path


def _card(path, **fields):
    card = {"input_size": [320, 240], "input_layout": "NCHW", "channel_order": "RGB", "mean": [0.485, 0.456, 0.406],
            "std": [0.229, 0.224, 0.225], "output_layout": "pytorch", "stride": STRIDE, "bodyparts": list(KEYPOINTS),
            "scores_output": "scores", "name": "test model", **fields}  # fmt: skip
    card_path(path).write_text(yaml.safe_dump(card))


def _peaks(rng, K, Hs, Ws):
    return rng.integers(1, Hs - 1, K), rng.integers(1, Ws - 1, K)


def test_pytorch_layout_with_location_refinement_both_views(tmp_path, rng):
    K, Hs, Ws = 6, 30, 40  # 320x240 input at stride 8; images 640x480: scale 0.5, no padding
    scores, locref, want = np.zeros((2, K, Hs, Ws)), np.zeros((2, 2 * K, Hs, Ws)), np.zeros((2, K, 3))
    for b in range(2):
        rows, cols = _peaks(rng, K, Hs, Ws)
        for k in range(K):
            scores[b, k] = rng.uniform(0, 0.3, (Hs, Ws))
            scores[b, k, rows[k], cols[k]] = 0.95 - 0.1 * k
            d = rng.uniform(-3, 3, 2)
            locref[b, 2 * k : 2 * k + 2, rows[k], cols[k]] = d / 7.2801
            want[b, k] = ((cols[k] * 8 + 4 + d[0]) / 0.5, (rows[k] * 8 + 4 + d[1]) / 0.5, 0.95 - 0.1 * k)
    path = _write_model(tmp_path / "m.onnx", scores, locref)
    _card(path, locref_output="locref")
    det = load_detector(path)
    image = np.zeros((480, 640, 3), np.uint8)
    left, right = det.stereo(image, image)
    np.testing.assert_allclose(left, want[0], atol=1e-4)
    np.testing.assert_allclose(right, want[1], atol=1e-4)


def test_tensorflow_layout_quadratic_refinement_and_letterbox(tmp_path, rng):
    K, Hs, Ws = 6, 32, 32  # 256x256 input; a 640x480 image is scaled by 0.4 and padded 32 px top and bottom
    centres = np.column_stack([rng.uniform(3, Ws - 4, K), rng.uniform(7, Hs - 8, K)])  # cells, sub-cell
    yy, xx = np.mgrid[0:Hs, 0:Ws]
    scores = np.zeros((1, Hs, Ws, K))
    for k, (cx, cy) in enumerate(centres):
        scores[0, ..., k] = np.clip(0.9 - 0.05 * ((xx - cx) ** 2 + (yy - cy) ** 2), 0, 1)
    path = _write_model(tmp_path / "tf.onnx", scores, input_shape=("B", 256, 256, 3))
    _card(path, input_size=[256, 256], input_layout="NHWC", output_layout="tensorflow")
    kp = load_detector(path)(np.zeros((480, 640, 3), np.uint8))
    want_x = (centres[:, 0] * 8 + 4) / 0.4
    want_y = (centres[:, 1] * 8 + 4 - 32) / 0.4
    np.testing.assert_allclose(kp[:, 0], want_x, atol=1e-6)  # a parabola's vertex is recovered exactly
    np.testing.assert_allclose(kp[:, 1], want_y, atol=1e-6)
    peak = 0.9 - 0.05 * ((np.round(centres) - centres) ** 2).sum(axis=1)
    np.testing.assert_allclose(kp[:, 2], peak, atol=1e-6)


def test_decode_without_refinement_on_a_flat_top_and_at_the_border():
    s = np.zeros((2, 5, 5))
    s[0, 2, 2] = s[0, 2, 3] = 0.8  # two equal cells: argmax takes the first, no vertex to fit
    s[1, 0, 4] = 0.7  # at the border: no neighbours on one side
    out = decode(s, None, 8.0)
    np.testing.assert_allclose(out[0], [2 * 8 + 4 + 4.0, 2 * 8 + 4, 0.8])  # vertex half-way to the twin
    np.testing.assert_allclose(out[1], [4 * 8 + 4, 0 * 8 + 4, 0.7])


def test_bodypart_map_and_fixed_batch(tmp_path):
    names = ["eye_l", "eye_r", "neck", "sh_l", "sh_r", "hip_l", "hip_r", "fin"]
    K, Hs, Ws = len(names), 30, 40
    scores = np.zeros((1, K, Hs, Ws))
    cells = [(5, 10), (5, 14), (8, 12), (10, 6), (10, 18), (20, 8), (20, 16), (28, 38)]
    for k, (r, c) in enumerate(cells):
        scores[0, k, r, c] = 0.9 if k != 1 else 0.6
    path = _write_model(tmp_path / "lab.onnx", scores, batch_fixed=True)
    mapping = {"eye_l": "nose_bridge", "eye_r": "nose_bridge", "neck": "neck", "sh_l": "left_shoulder",
               "sh_r": "right_shoulder", "hip_l": "left_hip", "hip_r": "right_hip"}  # fmt: skip
    _card(path, bodyparts=names, mapping=mapping)
    det = load_detector(path)
    left, right = det.stereo(np.zeros((480, 640, 3), np.uint8), np.zeros((480, 640, 3), np.uint8))  # two calls
    np.testing.assert_array_equal(left, right)
    # nose bridge = mean of the two eyes, likelihood the lower; the fin is not a keypoint
    assert left[0].tolist() == pytest.approx([(12 * 8 + 4) * 2, (5 * 8 + 4) * 2, 0.6])
    assert left[4].tolist() == pytest.approx([(8 * 8 + 4) * 2, (20 * 8 + 4) * 2, 0.9])  # left hip
    assert left[5].tolist() == pytest.approx([(16 * 8 + 4) * 2, (20 * 8 + 4) * 2, 0.9])


@pytest.mark.parametrize(
    "change, match",
    [
        ({"stride": None}, r"missing card field\(s\) \['stride'\]"),
        ({"output_layout": "caffe"}, r"card field 'output_layout' = 'caffe', expected one of"),
        ({"input_size": [320]}, r"card field 'input_size'"),
        ({"std": [0.2, 0, 0.2]}, r"card field 'std'"),
        ({"mapping": {"head": "nose_bridge"}}, r"card field 'mapping': bodypart 'head' is not among"),
        ({"scores_output": "heatmaps"}, r"card field 'scores_output' = 'heatmaps' is not among the outputs"),
        ({"colour": "blue"}, r"unknown card fields \['colour'\]"),
        ({"input_size": [100000, 100000]}, r"card field 'input_size' = \(100000, 100000\), expected two positive"),
        ({"mean": [float("nan"), 0.4, 0.4]}, r"card field 'mean' = \(nan, 0.4, 0.4\), expected three finite"),
        ({"std": [0.2, float("nan"), 0.2]}, r"card field 'std'"),
        ({"stride": float("inf")}, r"malformed card|card field 'stride'"),
        ({"input_size": [240, 320]}, r"input 'image' has shape \['B', 3, 240, 320\], the card says NCHW 240x320"),
        ({"input_layout": "NHWC"}, r"the card says NHWC 320x240 \(axis 1: 3, expected 240\)"),
        ({"mapping": {"nose_bridge": 3}}, r"bodypart 'nose_bridge' maps to 3: expected a keypoint name or a list"),
        ({"pcutoff": 0.0}, r"card field 'pcutoff' = 0.0, expected in \(0, 1\]"),
    ],
)
def test_bad_cards_name_the_field(tmp_path, change, match):
    path = _write_model(tmp_path / "m.onnx", np.zeros((1, 6, 30, 40)))
    _card(path, **{k: v for k, v in change.items() if v is not None})
    if change.get("stride", 1) is None:
        card = yaml.safe_load(card_path(path).read_text())
        del card["stride"]
        card_path(path).write_text(yaml.safe_dump(card))
    with pytest.raises(DetectorError, match=match) as info:
        load_detector(path)
    assert "m.card.yaml" in str(info.value) or "m.onnx" in str(info.value)


def test_model_outputs_that_do_not_match_the_card(tmp_path):
    path = _write_model(tmp_path / "m.onnx", np.zeros((1, 5, 30, 40)))  # five maps, the card lists six
    _card(path)
    det = load_detector(path)
    with pytest.raises(
        DetectorError, match=r"output 'scores' has shape \(1, 5, 30, 40\), the card says \(1, 6, H', W'\)"
    ):
        det(np.zeros((480, 640, 3), np.uint8))
    _card(path, output_layout="tensorflow")
    with pytest.raises(DetectorError, match="tensorflow layout"):
        load_detector(path)(np.zeros((480, 640, 3), np.uint8))


def test_bad_images_and_missing_files(tmp_path):
    path = _write_model(tmp_path / "m.onnx", np.zeros((2, 6, 30, 40)))
    _card(path)
    det = load_detector(path)
    with pytest.raises(
        DetectorError, match=r"image 0: expected an \(H, W, 3\) uint8 BGR array, got uint8 \(480, 640\)"
    ):
        det(np.zeros((480, 640), np.uint8))
    with pytest.raises(DetectorError, match="got float64"):
        det(np.zeros((480, 640, 3)))
    with pytest.raises(DetectorError, match="differ in size"):
        det.stereo(np.zeros((480, 640, 3), np.uint8), np.zeros((240, 320, 3), np.uint8))
    with pytest.raises(DetectorError, match="no such model file"):
        load_detector(tmp_path / "none.onnx")
    for not_a_file in ("", tmp_path):  # a blank --model, a folder
        with pytest.raises(DetectorError, match="no such model file"):
            load_detector(not_a_file)
    (tmp_path / "bare.onnx").write_bytes(path.read_bytes())
    with pytest.raises(DetectorError, match="cannot read the model card"):
        load_detector(tmp_path / "bare.onnx")
    with pytest.raises(DetectorError, match=r"image 1x2000 px shrinks to 0x240 .* too elongated"):
        det(np.zeros((2000, 1, 3), np.uint8))
    (tmp_path / "junk.onnx").write_bytes(b"not a model")
    _card(tmp_path / "junk.onnx")
    with pytest.raises(DetectorError, match="onnxruntime cannot load it"):
        load_detector(tmp_path / "junk.onnx")


def test_card_round_trip_defaults():
    card = ModelCard.from_dict({"input_size": [64, 48], "input_layout": "NCHW", "channel_order": "BGR", "mean": [0, 0, 0],
                                "std": [1, 1, 1], "output_layout": "pytorch", "stride": 4, "bodyparts": list(KEYPOINTS),
                                "scores_output": "s"})  # fmt: skip
    assert card.locref_output is None and card.locref_stdev == pytest.approx(7.2801) and card.letterbox


def test_onnxruntime_is_not_imported_with_the_package():
    code = "import sys, f2f_track, f2f_track.detect; print('onnxruntime' in sys.modules)"
    assert (
        subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
        == "False"
    )


def test_the_shipped_model_finds_rendered_divers(paper_rig):
    """A regression guard on models/f2f_diver_small.onnx: held-out renders (seed 2024, not used
    in training) are detected within its card's accuracy, give or take the small sample."""

    from f2f_track.sim.scenes import random_scene, render_scene

    model = REPO / "models" / "f2f_diver_small.onnx"
    det = load_detector(model)
    assert "FAILS ON REAL PHOTOS" in det.card.description and "render" in det.card.description  # it says what it is
    rng = np.random.default_rng(2024)
    errors = []
    for _ in range(10):
        r = render_scene(random_scene(rng, paper_rig), paper_rig, rng)
        left, right = det.stereo(r.left, r.right)
        for kp, uv, vis in ((left, r.uv_left, r.visible_left), (right, r.uv_right, r.visible_right)):
            errors += list(np.linalg.norm(kp[vis, :2] - uv[vis], axis=1))
    assert len(errors) > 60 and np.mean(errors) < 12.0 and np.median(errors) < 6.0
