"""Kalibr camchain YAML: ``cam0`` and ``cam1``, pinhole with ``radtan`` or ``equidistant``.

``cam1.T_cn_cnm1`` takes cam0 coordinates into cam1 (OpenCV's ``[R|T]``). Kalibr stores no
rectification; the rig computes it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from f2f_track.errors import CalibrationError
from f2f_track.geometry.camera import Camera
from f2f_track.geometry.rig import StereoRig
from f2f_track.io.calib.common import field_context
from f2f_track.io.yaml_fields import Doc, dump

__all__ = ["load", "save"]

_MODELS = ("radtan", "equidistant")


def _camera(doc: Doc) -> Camera:
    cam_model = doc.string("camera_model")
    if cam_model != "pinhole":
        raise doc.error("camera_model", f"camera model {cam_model!r} is not supported; expected 'pinhole'")
    model = doc.string("distortion_model")
    if model not in _MODELS:
        raise doc.error("distortion_model", f"unknown distortion model {model!r}; expected one of {_MODELS}")
    fu, fv, pu, pv = doc.array("intrinsics", (4,))
    D = doc.array("distortion_coeffs").ravel()
    if D.size != 4:
        raise doc.error("distortion_coeffs", f"Kalibr's {model} takes 4 coefficients, got {D.size}")
    size = doc.array("resolution", (2,))
    fields = {"K": doc.path("intrinsics"), "D": doc.path("distortion_coeffs"), "size": doc.path("resolution")}
    with field_context(doc.source, fields):
        return Camera([[fu, 0, pu], [0, fv, pv], [0, 0, 1]], D, size, model)


def load(path: Path) -> StereoRig:
    """Read a two-camera camchain. Raises CalibrationError naming the file and field."""
    doc = Doc.read(path)
    if "cam1" not in doc.data:
        raise doc.error("cam1", "missing: a single-camera camchain is not a stereo rig")
    cam0, cam1 = doc.sub("cam0"), doc.sub("cam1")
    left, right = _camera(cam0), _camera(cam1)
    M = cam1.array("T_cn_cnm1", (4, 4))
    if not np.allclose(M[3], (0, 0, 0, 1)):
        raise cam1.error("T_cn_cnm1", f"last row must be (0, 0, 0, 1), got {M[3].tolist()}")
    with field_context(path, {"R": "cam1.T_cn_cnm1", "T": "cam1.T_cn_cnm1"}):
        return StereoRig(left, right, M[:3, :3], M[:3, 3])


def _to_kalibr(cam: Camera) -> dict:
    if cam.K[0, 1] != 0:
        raise CalibrationError(f"skew {cam.K[0, 1]} cannot be written: Kalibr's pinhole has none", field="intrinsics")
    D = cam.D
    if cam.model == "radtan" and np.any(D[4:]):
        raise CalibrationError(f"Kalibr's radtan holds k1, k2, p1, p2; these are non-zero too: {D[4:].tolist()}",
                               field="distortion_coeffs")  # fmt: skip
    K = cam.K
    return {
        "camera_model": "pinhole",
        "intrinsics": [float(K[0, 0]), float(K[1, 1]), float(K[0, 2]), float(K[1, 2])],
        "distortion_model": cam.model,
        "distortion_coeffs": [float(v) for v in D[:4]],
        "resolution": [cam.size[0], cam.size[1]],
    }


def save(rig: StereoRig, path: Path) -> None:
    """Write ``cam0`` and ``cam1`` with ``cam1.T_cn_cnm1 = camL2camR``."""
    try:
        cam0, cam1 = _to_kalibr(rig.left), _to_kalibr(rig.right)
    except CalibrationError as exc:
        raise CalibrationError(str(exc).split(": ", 1)[-1], source=str(path), field=exc.field) from None
    cam1 = {"T_cn_cnm1": [[float(v) for v in row] for row in rig.camL2camR], **cam1, "cam_overlaps": [0]}
    dump({"cam0": {**cam0, "cam_overlaps": [1]}, "cam1": cam1}, path)
