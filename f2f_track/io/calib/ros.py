"""ROS camera_info YAML pairs (camera_calibration_parsers), one file per camera.

The pair's extrinsics are recovered from the rectification: with ``X_rectL = R1 X_L``,
``X_rectR = R2 X_R`` and ``X_rectR = X_rectL - (B, 0, 0)``, ``B = -P2[0,3] / P2[0,0]``:
``R = R2^T R1`` and ``T = R2^T (-B, 0, 0)``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from f2f_track.errors import CalibrationError
from f2f_track.geometry.camera import Camera
from f2f_track.geometry.rig import StereoRig
from f2f_track.io.calib.common import field_context
from f2f_track.io.yaml_fields import Doc, dump

__all__ = ["load", "save", "rig_from_docs", "extrinsics_from_rectification"]

_FROM_ROS = {"plumb_bob": "radtan", "rational_polynomial": "radtan", "equidistant": "equidistant"}
_FIELDS = {"K": "camera_matrix", "D": "distortion_coefficients", "model": "distortion_model", "size": "image_width"}


def _camera(doc: Doc) -> tuple[Camera, np.ndarray, np.ndarray]:
    model = doc.string("distortion_model")
    if model not in _FROM_ROS:
        raise doc.error("distortion_model", f"unknown distortion model {model!r}; expected one of {sorted(_FROM_ROS)}")
    K = doc.ros_matrix("camera_matrix", (3, 3))
    d = doc.sub("distortion_coefficients")
    D = d.array("data").ravel()
    size = (doc.get("image_width"), doc.get("image_height"))
    with field_context(doc.source, _FIELDS):
        cam = Camera(K, D, size, _FROM_ROS[model])
    return cam, doc.ros_matrix("rectification_matrix", (3, 3)), doc.ros_matrix("projection_matrix", (3, 4))


def load(left_path: Path, right_path: Path) -> StereoRig:
    """Read a left/right camera_info pair. Raises CalibrationError naming the file and field."""
    return rig_from_docs(Doc.read(left_path), Doc.read(right_path))


def extrinsics_from_rectification(R1: np.ndarray, R2: np.ndarray, P2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``camL2camR`` ``(R, T)`` of a rectified pair: ``R = R2^T R1``, ``T = R2^T (-tx, -ty, 0)``
    with ``(tx, ty) = -P2[:2, 3] / (fx, fy)`` (see the module)."""
    tx, ty = -P2[0, 3] / P2[0, 0], -P2[1, 3] / P2[1, 1]
    return R2.T @ R1, R2.T @ np.array([-tx, -ty, 0.0])


def rig_from_docs(left_doc: Doc, right_doc: Doc) -> StereoRig:
    """The rig of two camera_info mappings (files, or messages as dicts: :mod:`f2f_track.ros`)."""
    left, R1, P1 = _camera(left_doc)
    right, R2, P2 = _camera(right_doc)
    if abs(P1[0, 3]) > 1e-9 * P1[0, 0] or abs(P1[1, 3]) > 1e-9 * P1[1, 1]:
        raise left_doc.error("projection_matrix", f"P[:2, 3] = {P1[:2, 3].tolist()} != 0: this is not the left camera")
    tx, ty = -P2[0, 3] / P2[0, 0], -P2[1, 3] / P2[1, 1]
    if abs(ty) >= abs(tx):
        raise right_doc.error("projection_matrix", f"baseline from P[:2, 3] is ({tx}, {ty}) m: zero or vertical")
    for doc, Rr in ((left_doc, R1), (right_doc, R2)):
        if np.abs(Rr.T @ Rr - np.eye(3)).max() > 1e-6 or np.linalg.det(Rr) < 0:
            raise doc.error("rectification_matrix", "not a rotation")
    with field_context(right_doc.source, {"R": "rectification_matrix", "T": "projection_matrix"}):
        return StereoRig(left, right, *extrinsics_from_rectification(R1, R2, P2))


def ros_distortion(cam: Camera) -> tuple[str, np.ndarray]:
    """ROS's ``distortion_model`` and ``D`` of a camera; CalibrationError for more than 8
    coefficients (camera_info holds at most rational_polynomial's)."""
    D = cam.D_short
    if cam.model == "equidistant":
        return "equidistant", D
    if D.size <= 5:
        return "plumb_bob", np.concatenate([D, np.zeros(5 - D.size)])
    if D.size == 8:
        return "rational_polynomial", D
    raise CalibrationError(f"{D.size} distortion coefficients: ROS camera_info holds at most 8 (rational_polynomial)")


def _to_ros(cam: Camera, Rr: np.ndarray, P: np.ndarray, name: str) -> dict:
    model, D = ros_distortion(cam)
    mat = lambda a: {"rows": a.shape[0], "cols": a.shape[1], "data": [float(v) for v in a.ravel()]}  # noqa: E731
    return {
        "image_width": cam.size[0], "image_height": cam.size[1], "camera_name": name,
        "camera_matrix": mat(cam.K), "distortion_model": model,
        "distortion_coefficients": mat(D[None]), "rectification_matrix": mat(Rr),
        "projection_matrix": mat(P),
    }  # fmt: skip


def save(rig: StereoRig, left_path: Path, right_path: Path) -> None:
    """Write the pair with the rig's rectification (OpenCV stereoRectify, zero disparity)."""
    rect = rig.rectification
    for path, cam, Rr, P, name in ((left_path, rig.left, rect.R1, rect.P1, "left"),
                                   (right_path, rig.right, rect.R2, rect.P2, "right")):  # fmt: skip
        try:
            doc = _to_ros(cam, Rr, P, name)
        except CalibrationError as exc:
            raise CalibrationError(str(exc), source=str(path), field="distortion_coefficients") from None
        dump(doc, path)
