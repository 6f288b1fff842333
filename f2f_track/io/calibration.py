"""Calibration files: format detection and dispatch to the per-format modules.

Formats (see ../shared/FORMATS.md for the field names):

- ``opencv``: OpenCV FileStorage YAML or XML (``M1/D1``, ``K1/D1`` or ``cameraMatrix1/
  distCoeffs1`` namings, ``R``, ``T``, optional ``image_width``/``image_height`` or ``size``);
- ``ros``: a pair of ROS camera_info YAML files (left, right);
- ``kalibr``: a Kalibr camchain YAML (``cam0``, ``cam1``);
- ``orbslam``: an ORB-SLAM2 or ORB-SLAM3 stereo settings file (read only);
- ``dso``: DSO-style ``camera0.txt``/``camera1.txt`` with ``T_cam1_cam0`` or ``T_stereo`` beside
  them, or their folder (read only).
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator, Mapping
from pathlib import Path

import yaml

from f2f_track.errors import CalibrationError
from f2f_track.io.safe_yaml import YAMLLimitError, load_yaml
from f2f_track.rig import StereoRig

__all__ = ["detect_format", "load_rig", "save_rig", "FORMATS"]

FORMATS = ("opencv", "ros", "kalibr")  # written as well as read
READ_ONLY = ("orbslam", "dso")
_OPENCV_KEYS = ("M1", "K1", "cameraMatrix1")


def read_text(path: Path) -> str:
    try:
        return path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise CalibrationError(f"cannot read: {exc}", source=str(path)) from None


def parse_yaml(path: Path, text: str):
    try:
        return load_yaml(text)
    except yaml.YAMLError as exc:
        raise CalibrationError(f"not valid YAML: {exc}", source=str(path)) from None


def detect_format(path: Path) -> str:
    """Return ``opencv``, ``ros``, ``kalibr``, ``orbslam`` or ``dso`` from the file's content
    (a folder: ``dso``)."""
    from f2f_track.io.calib_dso import looks_like_dso
    from f2f_track.io.calib_orbslam import looks_like_orbslam

    if path.is_dir():
        if (path / "camera0.txt").is_file():
            return "dso"
        raise CalibrationError("a folder is read as a DSO-style calibration, but it has no camera0.txt",
                               source=str(path))  # fmt: skip
    text = read_text(path)
    if looks_like_dso(text):
        return "dso"
    if looks_like_orbslam(text):
        return "orbslam"
    head = text.lstrip()[:200]
    if head.startswith(("<?xml", "<opencv_storage")):
        return "opencv"
    try:  # a YAML 1.2 directive, '---' or '!!opencv-matrix' in a comment do not make a file OpenCV's
        doc = load_yaml(text)
    except YAMLLimitError as exc:
        raise CalibrationError(f"refused: {exc}", source=str(path)) from None
    except yaml.YAMLError as exc:
        if "!!opencv-matrix" in text or head.startswith("%YAML"):  # OpenCV's tags are not plain YAML
            return "opencv"
        raise CalibrationError(f"not valid YAML: {exc}", source=str(path)) from None
    if isinstance(doc, Mapping):
        if "cam0" in doc:
            return "kalibr"
        if "camera_matrix" in doc:
            return "ros"
        if any(k in doc for k in _OPENCV_KEYS):
            return "opencv"
    raise CalibrationError(
        "unrecognised calibration format: expected OpenCV FileStorage, a ROS camera_info, a "
        "Kalibr camchain, ORB-SLAM2/3 settings or a DSO-style camera0.txt", source=str(path),
    )  # fmt: skip


@contextlib.contextmanager
def field_context(source: Path, fieldmap: Mapping[str, str]) -> Iterator[None]:
    """Re-raise a CalibrationError from rig/camera validation with the file and its field name."""
    try:
        yield
    except CalibrationError as exc:
        if exc.source is not None:
            raise
        field = fieldmap.get(exc.field or "", exc.field)
        message = str(exc).split(": ", 1)[1] if exc.field else str(exc)
        raise CalibrationError(message, source=str(source), field=field) from None


def load_rig(path: Path, right_path: Path | None = None, image_size=None) -> StereoRig:
    """See :meth:`f2f_track.StereoRig.load`."""
    from f2f_track.io import calib_dso, calib_kalibr, calib_opencv, calib_orbslam, calib_ros

    fmt = detect_format(path)
    if fmt == "dso":
        return calib_dso.load(path, right_path)
    if fmt == "orbslam":
        if right_path is not None:
            raise CalibrationError("an ORB-SLAM settings file holds both cameras; give no right_path",
                                   source=str(right_path))  # fmt: skip
        return calib_orbslam.load(path, image_size)
    if fmt == "opencv":
        return calib_opencv.load(path, right_path, image_size)
    if right_path is not None and fmt == "kalibr":
        raise CalibrationError("a Kalibr camchain holds both cameras; give no right_path", source=str(right_path))
    if fmt == "kalibr":
        return calib_kalibr.load(path)
    if right_path is None:
        raise CalibrationError("a ROS camera_info holds one camera: give the right camera's file too", source=str(path))
    return calib_ros.load(path, right_path)


def save_rig(rig: StereoRig, path: Path, fmt: str = "opencv", right_path: Path | None = None) -> None:
    """See :meth:`f2f_track.StereoRig.save`."""
    from f2f_track.io import calib_kalibr, calib_opencv, calib_ros

    if fmt not in FORMATS:
        raise ValueError(f"format must be one of {FORMATS}, got {fmt!r}")
    if (fmt == "ros") != (right_path is not None):
        raise ValueError("right_path is needed for, and only for, the 'ros' format")
    if fmt == "opencv":
        calib_opencv.save(rig, path)
    elif fmt == "kalibr":
        calib_kalibr.save(rig, path)
    else:
        calib_ros.save(rig, path, right_path)
