"""Calibration files: detection, round trips through all three formats, malformed files, real rigs."""


import numpy as np
import pytest
import yaml

from f2f_track import CalibrationError, triangulate
from f2f_track.io import load_rig
from f2f_track.sim.frames import project_stereo

from ...conftest import CALIB
from .helpers import edit_yaml, points, same_parameters, save_load

ROS_CASES = {
    "unknown distortion model": ("right", lambda d: d.__setitem__("distortion_model", "kannala"), "distortion_model"),
    "wrong matrix shape": ("left", lambda d: d["camera_matrix"].__setitem__("rows", 2), "camera_matrix"),
    "vertical baseline": ("right", lambda d: d["projection_matrix"]["data"].__setitem__(7, -50.0), "projection_matrix"),
    "non-finite": ("left", lambda d: d["distortion_coefficients"]["data"].__setitem__(0, float("inf")), "distortion_coefficients.data"),
    "missing image size": ("left", lambda d: d.pop("image_height"), "image_height"),
    "not the left camera": ("left", lambda d: d["projection_matrix"]["data"].__setitem__(3, -40.0), "projection_matrix"),
}  # fmt: skip


@pytest.mark.parametrize("case", ROS_CASES)
def test_malformed_ros_names_field(case, tmp_path):
    side, edit, field = ROS_CASES[case]
    left, right = CALIB / "paper_640x480_left.ros.yaml", CALIB / "paper_640x480_right.ros.yaml"
    bad = edit_yaml(tmp_path, (left if side == "left" else right).name, edit)
    paths = (bad, right) if side == "left" else (left, bad)
    with pytest.raises(CalibrationError) as info:
        load_rig(*paths)
    assert info.value.field == field and info.value.source == str(bad)


def test_real_ros_pair_with_rectifying_rotation(shared_calib, tmp_path, rng):
    left_path = shared_calib / "irvlab_aqua_camera_front_left_rosinfo.yaml"
    right_path = shared_calib / "irvlab_aqua_camera_front_right_rosinfo.yaml"
    rig = load_rig(left_path, right_path)
    assert rig.baseline_m == pytest.approx(132.0558137537233 / 1445.783185870891, rel=1e-12)
    # OpenCV's stereoRectify on the recovered R, T reproduces the file's rectifying rotations
    R1 = np.reshape(yaml.safe_load(left_path.read_text())["rectification_matrix"]["data"], (3, 3))
    R2 = np.reshape(yaml.safe_load(right_path.read_text())["rectification_matrix"]["data"], (3, 3))
    assert np.degrees(np.arccos((np.trace(R1) - 1) / 2)) > 5
    np.testing.assert_allclose(rig.rectification.R1, R1, atol=1e-9)
    np.testing.assert_allclose(rig.rectification.R2, R2, atol=1e-9)
    P = points(rng)
    np.testing.assert_allclose(triangulate(rig, *project_stereo(rig, P)).P_cam, P, atol=1e-9)
    back = save_load(rig, "ros", tmp_path)
    same_parameters(rig, back)
