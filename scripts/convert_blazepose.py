#!/usr/bin/env python3
"""Convert MediaPipe's BlazePose tflite models (person detector, "full" landmarks) to ONNX.

The models come from the ``mediapipe==0.10.21`` wheel (later wheels ship no pose models):

    pip download --no-deps mediapipe==0.10.21 -d /tmp/mp

Run in a separate environment with the converter (tensorflow is large; keep it out of ours):

    python -m venv /tmp/conv && /tmp/conv/bin/pip install '.[convert]' onnxruntime
    /tmp/conv/bin/python scripts/convert_blazepose.py /tmp/mp/mediapipe-0.10.21-*.whl models/

The detector's weights are stored sparse (DENSIFY ops), which tf2onnx cannot read: each DENSIFY's
output is computed once by the tflite interpreter (the reference kernels: the XNNPACK delegate
does not keep intermediate tensors) and written back as a constant, the op removed. Both models
are then converted with tf2onnx (opset 17) and each ONNX model is checked against the tflite
interpreter on random inputs; the script prints the largest difference and the sha256 to put in
the card (models/blazepose_full.card.yaml). The tflite weights are float16; the ONNX files
store them so (``onnx_half_storage.py``: outputs bit-identical, half the bytes).
"""

from __future__ import annotations

import argparse
import hashlib
import sys
import tempfile
import zipfile
from pathlib import Path

from onnx_half_storage import half_storage, same_outputs

SOURCES = {  # name in the wheel -> (ONNX file, sha256 of the tflite file, lowest input value)
    "mediapipe/modules/pose_detection/pose_detection.tflite": (
        "blazepose_detector.onnx", "9ba9dd3d42efaaba86b4ff0122b06f29c4122e756b329d89dca1e297fd8f866c", -1.0),
    "mediapipe/modules/pose_landmark/pose_landmark_full.tflite": (
        "blazepose_landmarks_full.onnx", "e9a5c5cb17f736fafd4c2ec1da3b3d331d6edbe8a0d32395855aeb2cdfd64b9f", 0.0),
}  # fmt: skip
LICENCE_IN_WHEEL = "mediapipe-0.10.21.dist-info/LICENSE"


def sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def densify(src: Path, dst: Path) -> int:
    """Write ``src`` with every DENSIFY op's output as a constant; returns how many."""
    import numpy as np
    import tensorflow as tf
    from tensorflow.lite.python import schema_py_generated as schema
    from tensorflow.lite.tools import flatbuffer_utils

    reference_kernels = tf.lite.experimental.OpResolverType.BUILTIN_WITHOUT_DEFAULT_DELEGATES
    interp = tf.lite.Interpreter(model_path=str(src), experimental_preserve_all_tensors=True,
                                 experimental_op_resolver_type=reference_kernels)  # fmt: skip
    interp.allocate_tensors()
    inp = interp.get_input_details()[0]
    interp.set_tensor(inp["index"], np.zeros(inp["shape"], inp["dtype"]))
    interp.invoke()
    model = flatbuffer_utils.read_model(str(src))
    graph = model.subgraphs[0]
    codes = [max(c.builtinCode, c.deprecatedBuiltinCode) for c in model.operatorCodes]
    kept, n = [], 0
    for op in graph.operators:
        if codes[op.opcodeIndex] != schema.BuiltinOperator.DENSIFY:
            kept.append(op)
            continue
        buf = schema.BufferT()
        buf.data = np.frombuffer(interp.get_tensor(op.outputs[0]).tobytes(), np.uint8)
        model.buffers.append(buf)
        graph.tensors[op.outputs[0]].buffer = len(model.buffers) - 1
        sparse = graph.tensors[op.inputs[0]]
        sparse.buffer, sparse.sparsity = 0, None
        n += 1
    graph.operators = kept
    flatbuffer_utils.write_model(model, str(dst))
    return n


def check(tflite: Path, onnx_path: Path, low: float, trials: int = 3) -> dict[str, float]:
    """Largest absolute difference of each output (by shape), tflite interpreter against
    onnxruntime, on random inputs in the model's range [low, 1]."""
    import numpy as np
    import onnxruntime as ort
    import tensorflow as tf

    interp = tf.lite.Interpreter(model_path=str(tflite))
    interp.allocate_tensors()
    d = interp.get_input_details()[0]
    sess = ort.InferenceSession(str(onnx_path), providers=["CPUExecutionProvider"])
    rng = np.random.default_rng(0)
    worst: dict[str, float] = {}
    for _ in range(trials):
        x = rng.uniform(low, 1.0, d["shape"]).astype(np.float32)
        interp.set_tensor(d["index"], x)
        interp.invoke()
        ref = {o["name"]: interp.get_tensor(o["index"]) for o in interp.get_output_details()}
        for o, v in zip(sess.get_outputs(), sess.run(None, {sess.get_inputs()[0].name: x}), strict=True):
            key = "x".join(map(str, v.shape))
            worst[key] = max(worst.get(key, 0.0), float(np.abs(ref[o.name] - v).max()))
    return worst


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("wheel", type=Path, help="the mediapipe-0.10.21 wheel")
    ap.add_argument("out", type=Path, help="folder for the ONNX files (models/)")
    args = ap.parse_args(argv)
    import onnx
    from tf2onnx import convert

    args.out.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(args.wheel) as wheel, tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        (args.out / "LICENSE.mediapipe").write_bytes(wheel.read(LICENCE_IN_WHEEL))
        for member, (name, digest, low) in SOURCES.items():
            src = tmp / Path(member).name
            src.write_bytes(wheel.read(member))
            if sha256(src) != digest:
                print(f"{member}: sha256 {sha256(src)} is not {digest}: another release", file=sys.stderr)
                return 1
            dense = tmp / f"dense_{src.name}"
            n = densify(src, dense)
            dst, full = args.out / name, tmp / f"full_{name}"
            convert.from_tflite(str(dense), opset=17, output_path=str(full))
            model = onnx.load(str(full))
            half, kept = half_storage(model)
            onnx.save(model, str(dst))
            if not same_outputs(full, dst):
                print(f"{name}: the float16-stored model's outputs differ from the converted one's", file=sys.stderr)
                return 1
            diff = ", ".join(f"{k}: {v:.1e}" for k, v in check(src, dst, low).items())
            print(f"{name}: {n} DENSIFY ops made constant; {half} initializers float16, {kept} float32; "
                  f"max |tflite - onnx| per output {diff}; "
                  f"sha256 {sha256(dst)}; {dst.stat().st_size / 1e6:.1f} MB")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
