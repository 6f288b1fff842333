#!/usr/bin/env python3
"""Store an ONNX model's float32 weights as float16 where that loses nothing.

Converted TensorFlow Lite and TF.js models keep their weights in float16; the converters write
them out as float32, twice the bytes. Each float32 initializer whose every value is exactly a
float16 (the round trip float32 -> float16 -> float32 gives the same bits) is stored as float16
and read through a ``Cast`` back to float32, which onnxruntime folds into a constant when it
loads the model: the network computes with the very same float32 weights, and the file is about
half the size. Initializers that are not exactly float16 (weights folded by the converter) stay
float32.

    python scripts/onnx_half_storage.py models/x.onnx            # in place
    python scripts/onnx_half_storage.py in.onnx out.onnx

Needs ``onnx`` (the ``test`` extra) and, to check the result, onnxruntime: the script runs both
models on random inputs and exits non-zero unless the outputs are identical.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

MIN_ELEMENTS = 16  # small constants (shapes, scalars) are not worth a node


def half_storage(model) -> tuple[int, int]:
    """Rewrite ``model`` (an ``onnx.ModelProto``) in place; returns (initializers stored as
    float16, float32 initializers left)."""
    import onnx
    from onnx import TensorProto, helper, numpy_helper

    graph = model.graph
    converted, kept = 0, 0
    new_inits, casts = [], []
    for init in graph.initializer:
        if init.data_type != TensorProto.FLOAT:
            new_inits.append(init)
            continue
        w = numpy_helper.to_array(init)
        half = w.astype(np.float16)
        if w.size < MIN_ELEMENTS or not np.array_equal(half.astype(np.float32).view(np.uint32), w.view(np.uint32)):
            new_inits.append(init)
            kept += 1
            continue
        stored = numpy_helper.from_array(half, init.name + "__f16")
        new_inits.append(stored)
        casts.append(helper.make_node("Cast", [stored.name], [init.name], to=TensorProto.FLOAT,
                                      name=init.name + "__cast"))  # fmt: skip
        converted += 1
    del graph.initializer[:]
    graph.initializer.extend(new_inits)
    nodes = casts + list(graph.node)
    del graph.node[:]
    graph.node.extend(nodes)
    onnx.checker.check_model(model)
    return converted, kept


def _random_feed(session, rng: np.random.Generator) -> dict:
    feed = {}
    for i in session.get_inputs():
        shape = [d if isinstance(d, int) else 1 for d in i.shape]
        if "int" in i.type:
            feed[i.name] = rng.integers(0, 256, shape).astype(np.int32 if "int32" in i.type else np.int64)
        else:
            feed[i.name] = rng.uniform(-1.0, 1.0, shape).astype(np.float32)
    return feed


def same_outputs(a: Path, b: Path, trials: int = 3) -> bool:
    """True when the two models give bit-identical outputs on ``trials`` random inputs."""
    import onnxruntime as ort

    sa, sb = ort.InferenceSession(str(a)), ort.InferenceSession(str(b))
    rng = np.random.default_rng(0)
    for _ in range(trials):
        feed = _random_feed(sa, rng)
        for x, y in zip(sa.run(None, feed), sb.run(None, feed), strict=True):
            if not np.array_equal(np.asarray(x), np.asarray(y)):
                return False
    return True


def main(argv=None) -> int:
    import onnx

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("src", type=Path)
    ap.add_argument("dst", type=Path, nargs="?")
    args = ap.parse_args(argv)
    dst = args.dst or args.src
    model = onnx.load(str(args.src))
    before = args.src.stat().st_size
    converted, kept = half_storage(model)
    tmp = dst.with_name(dst.name + ".tmp")
    onnx.save(model, str(tmp))
    if not same_outputs(args.src, tmp):
        tmp.unlink()
        print(f"{args.src}: the float16-stored model's outputs differ; nothing written", file=sys.stderr)
        return 1
    tmp.replace(dst)
    print(f"{dst}: {converted} initializers stored as float16, {kept} kept float32, {before} -> "
          f"{dst.stat().st_size} bytes; outputs identical on random inputs")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
