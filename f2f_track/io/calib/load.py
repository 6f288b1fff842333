"""Calibration files: format detection, dispatch to the per-format modules, the default rig.

Formats (what is refused, and the SLAM systems' conventions: docs/log_format.md):

- ``opencv``: OpenCV FileStorage YAML or XML (``M1/D1``, ``K1/D1`` or ``cameraMatrix1/
  distCoeffs1`` namings, ``R``, ``T``, optional ``image_width``/``image_height`` or ``size``);
- ``ros``: a pair of ROS camera_info YAML files (left, right);
- ``kalibr``: a Kalibr camchain YAML (``cam0``, ``cam1``);
- ``orbslam``: an ORB-SLAM2 or ORB-SLAM3 stereo settings file (read only);
- ``dso``: DSO-style ``camera0.txt``/``camera1.txt`` with ``T_cam1_cam0`` or ``T_stereo`` beside
  them, or their folder (read only).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import yaml

from f2f_track.errors import CalibrationError
from f2f_track.geometry.rig import StereoRig
from f2f_track.io.calib import dso, kalibr, opencv, orbslam, ros
from f2f_track.io.calib.common import read_text
from f2f_track.io.safe_yaml import YAMLLimitError, load_yaml
from f2f_track.io.shipped import shipped

__all__ = ["detect_format", "load_rig", "save_rig", "FORMATS", "DEFAULT_RIG"]

#: The rig every command uses without ``--rig``: the paper's 640x480 stereo pair (calib/README.md).
DEFAULT_RIG = shipped("calib", "paper_640x480.yaml")

FORMATS = ("opencv", "ros", "kalibr")  # written as well as read
READ_ONLY = ("orbslam", "dso")
_OPENCV_KEYS = ("M1", "K1", "cameraMatrix1")


def detect_format(path: Path) -> str:
    """Return ``opencv``, ``ros``, ``kalibr``, ``orbslam`` or ``dso`` from the file's content
    (a folder: ``dso``)."""
    if path.is_dir():
        if (path / "camera0.txt").is_file():
            return "dso"
        raise CalibrationError("a folder is read as a DSO-style calibration, but it has no camera0.txt",
                               source=str(path))  # fmt: skip
    text = read_text(path)
    if dso.looks_like_dso(text):
        return "dso"
    if orbslam.looks_like_orbslam(text):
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


def load_rig(path, right_path=None, *, image_size=None) -> StereoRig:
    """Load a rig, detecting the format from the file's content.

    Parameters
    ----------
    path : str or Path
        OpenCV FileStorage (YAML/XML), a Kalibr camchain, a ROS camera_info of the left camera,
        ORB-SLAM2/3 stereo settings, or a DSO-style ``camera0.txt`` (or its folder).
    right_path : str or Path, optional
        The right camera's ROS camera_info; or, for OpenCV, a second FileStorage (OpenCV's
        ``stereo_calib`` writes intrinsics and extrinsics to two files); or DSO's ``camera1.txt``.
    image_size : tuple of int, optional
        ``(width_px, height_px)``, for OpenCV and ORB-SLAM files that do not store it.

    Raises
    ------
    CalibrationError
        Unreadable or unrecognised file, or any invalid field; names the file and field.
    """
    path, right_path = Path(path), None if right_path is None else Path(right_path)
    fmt = detect_format(path)
    if fmt == "dso":
        return dso.load(path, right_path)
    if fmt == "orbslam":
        if right_path is not None:
            raise CalibrationError("an ORB-SLAM settings file holds both cameras; give no right_path",
                                   source=str(right_path))  # fmt: skip
        return orbslam.load(path, image_size)
    if fmt == "opencv":
        return opencv.load(path, right_path, image_size)
    if right_path is not None and fmt == "kalibr":
        raise CalibrationError("a Kalibr camchain holds both cameras; give no right_path", source=str(right_path))
    if fmt == "kalibr":
        return kalibr.load(path)
    if right_path is None:
        raise CalibrationError("a ROS camera_info holds one camera: give the right camera's file too", source=str(path))
    return ros.load(path, right_path)


def save_rig(rig: StereoRig, path, fmt: str = "opencv", right_path=None) -> None:
    """Write the rig atomically: ``opencv`` FileStorage (default; with the image size), ``kalibr``,
    or ``ros`` (``path`` for the left camera_info, ``right_path`` for the right one)."""
    path, right_path = Path(path), None if right_path is None else Path(right_path)
    if fmt not in FORMATS:
        raise ValueError(f"format must be one of {FORMATS}, got {fmt!r}")
    if (fmt == "ros") != (right_path is not None):
        raise ValueError("right_path is needed for, and only for, the 'ros' format")
    if fmt == "opencv":
        opencv.save(rig, path)
    elif fmt == "kalibr":
        kalibr.save(rig, path)
    else:
        ros.save(rig, path, right_path)
