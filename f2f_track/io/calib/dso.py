"""DSO-style stereo calibrations (DSO, Stereo DSO, SOS-SLAM): ``camera0.txt``, ``camera1.txt``
and the extrinsics beside them, read only.

A camera file (DSO's ``Undistort`` format): line 1 the model and its parameters, ``Pinhole fx
fy cx cy 0`` or ``RadTan fx fy cx cy k1 k2 p1 p2`` (``EquiDistant``/``KannalaBrandt`` ``... k1 k2
k3 k4``: equidistant); line 2 the image ``width height``; lines 3-4 DSO's own output
rectification (not ours: we detect on the raw images). A principal point below 1 (both
coordinates) means relative intrinsics, DSO's way: ``fx = fx_rel w``, ``cx = cx_rel w - 0.5``
(pixel centres), likewise for y.
The extrinsics: ``T_cam1_cam0`` (SOS-SLAM's ``calib.yaml``: cam0 coordinates into cam1, our
``camL2camR``) or ``T_stereo`` (Stereo DSO's ``T_stereo.yaml``, the same transform), a 16-number
list or a ``rows/cols/data`` map.

``load_rig`` takes the folder, or ``camera0.txt`` (with ``camera1.txt`` beside it or as
the second path).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from f2f_track.errors import CalibrationError
from f2f_track.geometry.camera import Camera
from f2f_track.geometry.rig import StereoRig
from f2f_track.io.calib.common import field_context, parse_yaml, read_text

__all__ = ["load", "looks_like_dso", "EXTRINSICS_FILES"]

_MODELS = {"pinhole": ("radtan", (4, 5)), "radtan": ("radtan", (8,)), "equidistant": ("equidistant", (8,)),
           "kannalabrandt": ("equidistant", (8,))}  # model, how many numbers follow the name
EXTRINSICS_FILES = ("calib.yaml", "T_stereo.yaml")
_EXTRINSICS_KEYS = ("T_cam1_cam0", "T_stereo")


def looks_like_dso(text: str) -> bool:
    first = text.strip().split("\n", 1)[0].split()
    return bool(first) and first[0].lower() in _MODELS


def _camera(path: Path) -> Camera:
    lines = [ln.split() for ln in read_text(path).splitlines() if ln.strip()]
    if len(lines) < 2:
        raise CalibrationError("expected the model line and the 'width height' line", source=str(path), field="line 1")
    name = lines[0][0].lower()
    if name not in _MODELS:
        raise CalibrationError(f"camera model {lines[0][0]!r}; expected one of Pinhole, RadTan, EquiDistant",
                               source=str(path), field="line 1")  # fmt: skip
    model, n = _MODELS[name]
    try:
        vals = [float(v) for v in lines[0][1:]]
        w, h = (float(v) for v in lines[1][:2])
    except ValueError as exc:
        raise CalibrationError(f"not a number ({exc})", source=str(path), field="line 1-2") from None
    if len(vals) not in n:
        raise CalibrationError(f"{lines[0][0]} takes {' or '.join(map(str, n))} numbers, got {len(vals)}",
                               source=str(path), field="line 1")  # fmt: skip
    fx, fy, cx, cy = vals[:4]
    if cx < 1.0 and cy < 1.0:  # relative to the image: DSO tells them so by the principal point
        fx, fy, cx, cy = fx * w, fy * h, cx * w - 0.5, cy * h - 0.5
    D = [0.0] * 4 if name == "pinhole" else vals[4:8]
    if name == "pinhole" and len(vals) == 5 and vals[4] != 0.0:
        raise CalibrationError(f"FOV distortion omega={vals[4]} is not supported (only 0)", source=str(path),
                               field="line 1")  # fmt: skip
    with field_context(path, {"K": "line 1", "D": "line 1", "size": "line 2"}):
        return Camera([[fx, 0, cx], [0, fy, cy], [0, 0, 1]], D, (w, h), model)


def _extrinsics(folder: Path) -> tuple[np.ndarray, Path, str]:
    for name in EXTRINSICS_FILES:
        path = folder / name
        if not path.is_file():
            continue
        doc = parse_yaml(path, read_text(path))
        for key in _EXTRINSICS_KEYS:
            if isinstance(doc, dict) and key in doc:
                value = doc[key]
                data = value.get("data") if isinstance(value, dict) else value
                try:
                    M = np.array(data, dtype=np.float64).reshape(4, 4)
                except (TypeError, ValueError):
                    raise CalibrationError("expected 16 numbers (a 4x4 transform)", source=str(path),
                                           field=key) from None  # fmt: skip
                if not np.isfinite(M).all() or not np.allclose(M[3], (0, 0, 0, 1)):
                    raise CalibrationError("not a rigid 4x4 transform (finite, last row 0 0 0 1)", source=str(path),
                                           field=key)  # fmt: skip
                return M, path, key
    raise CalibrationError(f"no stereo extrinsics beside the camera files: expected {' or '.join(EXTRINSICS_FILES)} "
                           f"with {' or '.join(_EXTRINSICS_KEYS)}", source=str(folder))  # fmt: skip


def load(path: Path, right_path: Path | None = None) -> StereoRig:
    """Read a DSO-style stereo calibration (see the module). Raises CalibrationError."""
    folder = path if path.is_dir() else path.parent
    left_path = folder / "camera0.txt" if path.is_dir() else path
    right_path = right_path or folder / "camera1.txt"
    if not right_path.is_file():
        raise CalibrationError("the right camera's camera1.txt is missing", source=str(right_path))
    left, right = _camera(left_path), _camera(right_path)
    M, source, key = _extrinsics(folder)
    # a near-orthonormal 4-decimal rotation (as SOS-SLAM's files are) made exactly orthonormal
    U, _, Vt = np.linalg.svd(M[:3, :3])
    R = U @ Vt
    if np.abs(R - M[:3, :3]).max() > 5e-3:
        raise CalibrationError("the rotation is not orthonormal", source=str(source), field=key)
    with field_context(source, {"R": key, "T": key}):
        return StereoRig(left, right, R, M[:3, 3])
