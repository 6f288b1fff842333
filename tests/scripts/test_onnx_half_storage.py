"""scripts/onnx_half_storage.py: float16 storage that loses nothing, and refuses what would."""

import importlib.util

import numpy as np
import pytest

from ..conftest import REPO

onnx = pytest.importorskip("onnx")
_spec = importlib.util.spec_from_file_location("onnx_half_storage", REPO / "scripts" / "onnx_half_storage.py")
half = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(half)


def _model(w_exact: np.ndarray, w_other: np.ndarray):
    from onnx import TensorProto, helper, numpy_helper

    x = helper.make_tensor_value_info("x", TensorProto.FLOAT, [1, 32])
    y = helper.make_tensor_value_info("y", TensorProto.FLOAT, [1, 32])
    nodes = [helper.make_node("MatMul", ["x", "a"], ["h"]), helper.make_node("MatMul", ["h", "b"], ["y"])]
    inits = [numpy_helper.from_array(w_exact, "a"), numpy_helper.from_array(w_other, "b")]
    graph = helper.make_graph(nodes, "g", [x], [y], inits)
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 17)])
    model.ir_version = 8  # the shipped files' IR version; the newest onnx writes one onnxruntime 1.19 refuses
    return model


def test_exact_float16_weights_are_stored_half_and_compute_the_same(tmp_path):
    rng = np.random.default_rng(3)
    exact = rng.normal(size=(32, 32)).astype(np.float16).astype(np.float32)  # float16 weights, as tflite keeps
    other = rng.normal(size=(32, 32)).astype(np.float32)  # not representable: must stay float32
    src, dst = tmp_path / "m.onnx", tmp_path / "h.onnx"
    onnx.save(_model(exact, other), str(src))
    m = onnx.load(str(src))
    assert half.half_storage(m) == (1, 1)
    onnx.save(m, str(dst))
    kinds = {i.name: i.data_type for i in onnx.load(str(dst)).graph.initializer}
    assert kinds == {"a__f16": onnx.TensorProto.FLOAT16, "b": onnx.TensorProto.FLOAT}
    assert half.same_outputs(src, dst)
    assert dst.stat().st_size < src.stat().st_size


def test_a_model_whose_outputs_would_change_is_not_written(tmp_path, monkeypatch):
    rng = np.random.default_rng(4)
    exact = rng.normal(size=(32, 32)).astype(np.float16).astype(np.float32)
    src, dst = tmp_path / "m.onnx", tmp_path / "out.onnx"
    onnx.save(_model(exact, exact), str(src))
    monkeypatch.setattr(half, "same_outputs", lambda a, b, trials=3: False)
    assert half.main([str(src), str(dst)]) == 1
    assert not dst.exists() and not (tmp_path / "out.onnx.tmp").exists()
