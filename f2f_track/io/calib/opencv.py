"""OpenCV FileStorage stereo calibrations (YAML or XML), read and written with ``cv2.FileStorage``.

Read: intrinsics as ``M1/M2``, ``K1/K2`` or ``cameraMatrix1/cameraMatrix2``; distortion as
``D1/D2`` or ``distCoeffs1/distCoeffs2`` (4, 5, 8, 12 or 14 coefficients, row or column);
``R``, ``T`` (X_R = R X_L + T); image size from ``image_width``/``image_height``, ``size`` or
``imageSize``, else from the caller. An optional string ``distortion_model`` (``radtan``,
``plumb_bob``, ``rational_polynomial``, ``equidistant``, ``fisheye``) defaults to ``radtan``.
Two files (OpenCV's ``stereo_calib`` writes ``intrinsics.yml`` and ``extrinsics.yml``) are read as one.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from f2f_track.errors import CalibrationError
from f2f_track.geometry.camera import Camera
from f2f_track.geometry.rig import StereoRig
from f2f_track.io.calib.common import field_context
from f2f_track.io.outputs import atomic_path

__all__ = ["load", "save"]

_NAMES = {
    "K1": ("M1", "K1", "cameraMatrix1"),
    "K2": ("M2", "K2", "cameraMatrix2"),
    "D1": ("D1", "distCoeffs1"),
    "D2": ("D2", "distCoeffs2"),
    "R": ("R",),
    "T": ("T",),
}
_MODELS = {"radtan": "radtan", "plumb_bob": "radtan", "rational_polynomial": "radtan",
           "equidistant": "equidistant", "fisheye": "equidistant"}  # fmt: skip


class _Storage:
    """One or two open FileStorage files looked up as one."""

    def __init__(self, paths: list[Path]):
        self.paths, self.files = paths, []
        for p in paths:
            try:
                fs = cv2.FileStorage(str(p), cv2.FILE_STORAGE_READ)
            except (cv2.error, SystemError) as exc:  # OpenCV 5 raises SystemError on a truncated file
                detail = getattr(exc, "err", None) or str(exc.__cause__ or exc)
                raise CalibrationError(f"OpenCV cannot parse it as FileStorage YAML/XML: {detail}",
                                       source=str(p)) from None  # fmt: skip
            if not fs.isOpened():
                raise CalibrationError("OpenCV cannot open it", source=str(p))
            if not fs.root().isMap():  # a list or a scalar at the top: getNode would assert
                raise CalibrationError("the file's top level is not a mapping of named fields", source=str(p))
            self.files.append(fs)
        self.source = " + ".join(str(p) for p in paths)

    def node(self, names: tuple[str, ...]):
        for fs in self.files:
            for n in names:
                node = fs.getNode(n)
                if not node.empty() and not node.isNone():
                    return n, node
        return names[0], None

    def matrix(self, key: str, required: bool = True):
        name, node = self.node(_NAMES[key])
        if node is None:
            if required:
                raise CalibrationError(
                    f"missing (looked for {' or '.join(_NAMES[key])})", source=self.source, field=name
                )
            return name, None
        value = _read_matrix(node, self.source, name)
        if value is None:
            raise CalibrationError("expected an !!opencv-matrix or a list of numbers", source=self.source, field=name)
        return name, np.asarray(value, dtype=np.float64)

    def size(self, image_size):
        _, w = self.node(("image_width",))
        _, h = self.node(("image_height",))
        if w is not None and h is not None:
            return (w.real(), h.real())
        name, node = self.node(("size", "imageSize", "image_size"))
        if node is not None:
            seq = _read_matrix(node, self.source, name)
            return tuple(np.asarray(seq, dtype=np.float64).ravel()) if seq is not None else node.string()
        if image_size is None:
            raise CalibrationError(
                "image size missing: the file has no image_width/image_height or size; "
                "pass image_size=(width_px, height_px)",
                source=self.source,
                field="image_width",
            )
        return image_size

    def model(self) -> str:
        name, node = self.node(("distortion_model",))
        if node is None:
            return "radtan"
        model = node.string()
        if model not in _MODELS:
            raise CalibrationError(f"unknown distortion model {model!r}; expected one of {sorted(_MODELS)}",
                                   source=self.source, field=name)  # fmt: skip
        return _MODELS[model]


def _read_matrix(node, source: str, name: str):
    """An !!opencv-matrix or a list of numbers as an array; None if the node is neither."""
    if not node.isMap():
        return _sequence(node)
    dt = node.getNode("dt").string()
    if dt not in ("d", "f"):
        raise CalibrationError(f"!!opencv-matrix of type dt: {dt!r}; calibrations are 'd' (double) or 'f' (float)",
                               source=source, field=name)  # fmt: skip
    try:
        return node.mat()
    except (cv2.error, SystemError):
        raise CalibrationError("malformed !!opencv-matrix: rows x cols does not match its data",
                               source=source, field=name) from None  # fmt: skip


def _sequence(node):
    if not node.isSeq():
        return None
    items = [node.at(i) for i in range(node.size())]
    if not all(it.isReal() or it.isInt() for it in items):
        return None
    return [it.real() for it in items]


def load(path: Path, second: Path | None = None, image_size=None) -> StereoRig:
    """Read a rig from one or two FileStorage files. Raises CalibrationError naming file and field."""
    st = _Storage([path] + ([second] if second is not None else []))
    names, values = {}, {}
    for key in _NAMES:
        names[key], values[key] = st.matrix(key)
    size = st.size(image_size)
    model = st.model()
    with field_context(st.source, {"K": names["K1"], "D": names["D1"], "size": "image_width"}):
        left = Camera(values["K1"], values["D1"], size, model)
    with field_context(st.source, {"K": names["K2"], "D": names["D2"], "size": "image_width"}):
        right = Camera(values["K2"], values["D2"], size, model)
    with field_context(st.source, {}):
        return StereoRig(left, right, _shaped(values["R"], (3, 3), st, "R"), _shaped(values["T"], (3,), st, "T"))


def _shaped(a: np.ndarray, shape, st: _Storage, name: str) -> np.ndarray:
    if a.size != int(np.prod(shape)):
        raise CalibrationError(f"expected {int(np.prod(shape))} numbers (shape {shape}), got shape {a.shape}",
                               source=st.source, field=name)  # fmt: skip
    return a.reshape(shape)


def save(rig: StereoRig, path: Path) -> None:
    """Write ``M1, D1, M2, D2, R, T``, the rectification ``R1, R2, P1, P2``, the image size and
    the distortion model. YAML or XML by the file's extension (.yml, .yaml, .xml); whole or not
    at all (:func:`f2f_track.io.outputs.atomic_path`)."""
    with atomic_path(path) as tmp:
        _save(rig, tmp, path)


def _save(rig: StereoRig, tmp: Path, path: Path) -> None:
    fs = cv2.FileStorage(str(tmp), cv2.FILE_STORAGE_WRITE)
    if not fs.isOpened():
        raise CalibrationError("cannot open for writing", source=str(path))
    try:
        fs.write("image_width", rig.size[0])
        fs.write("image_height", rig.size[1])
        fs.write("distortion_model", rig.left.model)
        for name, value in (("M1", rig.left.K), ("D1", rig.left.D_short[None]), ("M2", rig.right.K),
                            ("D2", rig.right.D_short[None]), ("R", rig.R), ("T", rig.T[:, None])):  # fmt: skip
            fs.write(name, np.ascontiguousarray(value))
        rect = rig.rectification
        for name in ("R1", "R2", "P1", "P2"):
            fs.write(name, np.ascontiguousarray(getattr(rect, name)))
    finally:
        fs.release()
