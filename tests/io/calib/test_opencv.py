"""Calibration files: detection, round trips through all three formats, malformed files, real rigs."""


import numpy as np
import pytest

from f2f_track import CalibrationError
from f2f_track.io import load_rig

from ...conftest import CALIB
from .helpers import same_parameters


def test_opencv_sample_two_files_and_namings(tmp_path, paper_rig):
    """OpenCV's stereo_calib: intrinsics.yml (M1, D1, M2, D2) and extrinsics.yml (R, T), no size."""
    import cv2

    fs = cv2.FileStorage(str(tmp_path / "intrinsics.yml"), cv2.FILE_STORAGE_WRITE)
    for k, v in (("M1", paper_rig.left.K), ("D1", paper_rig.left.D_short[:, None]),
                 ("M2", paper_rig.right.K), ("D2", paper_rig.right.D_short[None])):  # fmt: skip
        fs.write(k, v)
    fs.release()
    fs = cv2.FileStorage(str(tmp_path / "extrinsics.yml"), cv2.FILE_STORAGE_WRITE)
    fs.write("R", paper_rig.R)
    fs.write("T", paper_rig.T[:, None])
    fs.release()
    with pytest.raises(CalibrationError, match="image size missing"):
        load_rig(tmp_path / "intrinsics.yml", tmp_path / "extrinsics.yml")
    rig = load_rig(tmp_path / "intrinsics.yml", tmp_path / "extrinsics.yml", image_size=(640, 480))
    same_parameters(rig, paper_rig)


def test_cameramatrix_naming(tmp_path, paper_rig):
    import cv2

    fs = cv2.FileStorage(str(tmp_path / "c.yaml"), cv2.FILE_STORAGE_WRITE)
    for k, v in (("cameraMatrix1", paper_rig.left.K), ("distCoeffs1", paper_rig.left.D_short),
                 ("cameraMatrix2", paper_rig.right.K), ("distCoeffs2", paper_rig.right.D_short),
                 ("R", paper_rig.R), ("T", paper_rig.T)):  # fmt: skip
        fs.write(k, v)
    fs.write("size", np.array([[640, 480]], dtype=np.float64))
    fs.release()
    same_parameters(load_rig(tmp_path / "c.yaml"), paper_rig)


def _edit_opencv(tmp_path, old, new):
    text = (CALIB / "paper_640x480.yaml").read_text()
    assert old in text
    path = tmp_path / "bad.yaml"
    path.write_text(text.replace(old, new, 1))
    return path


OPENCV_CASES = {
    "missing field": ("M2:", "M9:", "M2"),
    "wrong shape": ("rows: 3\n   cols: 3\n   dt: d\n   data: [ 464.", "rows: 1\n   cols: 3\n   dt: d\n   data: [ 464.", "M1"),
    "non-positive focal length": ("data: [ 464.,", "data: [ -464.,", "M1"),
    "unknown distortion model": ("distortion_model: radtan", "distortion_model: omnidir", "distortion_model"),
    "missing image size": ("image_width: 640\n", "", "image_width"),
    "wrong number of coefficients": ("cols: 4\n   dt: d\n   data: [ -0.28000000000000003, 0.089999999999999997,\n       0.00080000000000000004, -0.00059999999999999995 ]",
                                     "cols: 3\n   dt: d\n   data: [ -0.28, 0.09, 0.0008 ]", "D1"),
}  # fmt: skip


@pytest.mark.parametrize("case", OPENCV_CASES)
def test_malformed_opencv_names_field(case, tmp_path):
    old, new, field = OPENCV_CASES[case]
    path = _edit_opencv(tmp_path, old, new)
    with pytest.raises(CalibrationError) as info:
        load_rig(path)
    assert info.value.field == field and str(path) in str(info.value)
