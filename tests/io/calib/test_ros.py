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


def _rig_with_D(base, D_left, D_right):
    from f2f_track import Camera, StereoRig

    return StereoRig(Camera(base.left.K, D_left, base.size), Camera(base.right.K, D_right, base.size), base.R, base.T)


@pytest.mark.parametrize(("n", "model"), [(4, "plumb_bob"), (5, "plumb_bob"), (8, "rational_polynomial")])
def test_ros_pairs_round_trip_each_distortion_length(tmp_path, strong_rig, n, model):
    D = [-0.28, 0.09, 8e-4, -6e-4, -0.012, 0.002, -0.001, 0.0005][:n]
    rig = _rig_with_D(strong_rig, D, [d * 0.97 for d in D])
    back = save_load(rig, "ros", tmp_path)
    same_parameters(back, rig, tol=1e-9)
    for side in ("l", "r"):
        doc = yaml.safe_load((tmp_path / f"{side}.yaml").read_text())
        assert doc["distortion_model"] == model and len(doc["distortion_coefficients"]["data"]) == max(n, 5)
        assert doc["camera_name"] == {"l": "left", "r": "right"}[side]


def test_ros_extrinsics_from_a_rectification_with_a_vertical_part(rng):
    """T = R2^T (-tx, -ty, 0) with (tx, ty) = -P2[:2, 3] / (fx, fy): fx and fy differ, the
    rectified baseline has a vertical part."""
    from f2f_track.geometry.se3 import so3_exp
    from f2f_track.io.calib.ros import extrinsics_from_rectification

    R1, R2 = so3_exp(rng.normal(0, 0.05, 3)), so3_exp(rng.normal(0, 0.05, 3))
    fx, fy, bx, by = 500.0, 520.0, 0.12, 0.01
    P2 = np.array([[fx, 0, 320, -fx * bx], [0, fy, 240, -fy * by], [0, 0, 1, 0]])
    R, T = extrinsics_from_rectification(R1, R2, P2)
    np.testing.assert_allclose(R, R2.T @ R1, atol=1e-15)
    np.testing.assert_allclose(T, R2.T @ np.array([-bx, -by, 0.0]), atol=1e-15)


def _pair(tmp_path, edit_left=None, edit_right=None):
    left, right = CALIB / "paper_640x480_left.ros.yaml", CALIB / "paper_640x480_right.ros.yaml"
    if edit_left:
        left = edit_yaml(tmp_path, left.name, edit_left, "left.yaml")
    if edit_right:
        right = edit_yaml(tmp_path, right.name, edit_right, "right.yaml")
    return left, right


def _set(key, index, value):
    return lambda d: d[key]["data"].__setitem__(index, value)


def test_rounding_residue_in_the_left_projection_is_not_a_baseline(tmp_path):
    """Calibrators write P[:2, 3] of the left camera as 0 or a rounding residue: below 1e-9 of
    its own focal length (fx for u, fy for v) it is zero."""
    P = yaml.safe_load((CALIB / "paper_640x480_left.ros.yaml").read_text())["projection_matrix"]["data"]
    fx, fy = P[0], P[5]
    ok = _pair(tmp_path, lambda d: (_set("projection_matrix", 3, 0.6e-9 * fx)(d), _set("projection_matrix", 7, 0.9e-9 * fy)(d)))
    load_rig(*ok)
    for index, value in ((3, 2e-9 * fx), (7, 2e-9 * fy), (7, -40.0)):
        bad = _pair(tmp_path, _set("projection_matrix", index, value))
        with pytest.raises(CalibrationError, match="not the left camera") as err:
            load_rig(*bad)
        assert err.value.field == "projection_matrix"


def test_a_right_projection_with_a_small_vertical_part_is_a_pair_and_a_large_one_is_not(tmp_path):
    P = yaml.safe_load((CALIB / "paper_640x480_right.ros.yaml").read_text())["projection_matrix"]["data"]
    tx = -P[3] / P[0]
    rig = load_rig(*_pair(tmp_path, edit_right=_set("projection_matrix", 7, -P[5] * 0.2 * tx)))
    assert rig.T[1] != 0.0 and abs(rig.T[1]) < abs(rig.T[0])
    with pytest.raises(CalibrationError, match="zero or vertical") as err:
        load_rig(*_pair(tmp_path, edit_right=_set("projection_matrix", 7, -P[5] * 1.5 * tx)))
    assert err.value.field == "projection_matrix"


@pytest.mark.parametrize(("side", "edit", "field"), [
    ("left", lambda d: d["rectification_matrix"].__setitem__("data", [1.01, 0, 0, 0, 1.01, 0, 0, 0, 1.01]),
     "rectification_matrix"),
    ("right", lambda d: d["rectification_matrix"].__setitem__("data", [1, 0, 0, 0, 1, 0, 0, 0, -1]),
     "rectification_matrix"),
    ("right", lambda d: d["projection_matrix"]["data"].__setitem__(3, 40.0), "projection_matrix"),
    ("right", lambda d: d["rectification_matrix"].__setitem__("data", [0, -1, 0, 1, 0, 0, 0, 0, 1]),
     "rectification_matrix"),
    ("left", lambda d: d["camera_matrix"]["data"].__setitem__(0, -500.0), "camera_matrix"),
    ("right", lambda d: d.__setitem__("image_width", 0), "image_width"),
    ("left", lambda d: d["distortion_coefficients"].__setitem__("data", [0.1, 0.2, 0.3]), "distortion_coefficients"),
])  # fmt: skip
def test_a_bad_camera_info_is_refused_naming_its_file_and_field(tmp_path, side, edit, field):
    left, right = _pair(tmp_path, edit if side == "left" else None, edit if side == "right" else None)
    with pytest.raises(CalibrationError) as err:
        load_rig(left, right)
    assert err.value.source == str(left if side == "left" else right) and err.value.field == field, str(err.value)
