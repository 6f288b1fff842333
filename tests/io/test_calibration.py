"""Calibration files: detection, round trips through all three formats, malformed files, real rigs."""

import shutil

import numpy as np
import pytest
import yaml

from f2f_track import CalibrationError, StereoRig, triangulate
from f2f_track.io import load_rig, save_rig
from f2f_track.io.calib import detect_format
from f2f_track.sim.frames import project_stereo

from ..conftest import CALIB


def _same_parameters(a: StereoRig, b: StereoRig, tol=1e-9):
    for ca, cb in ((a.left, b.left), (a.right, b.right)):
        assert ca.model == cb.model and ca.size == cb.size
        np.testing.assert_allclose(ca.K, cb.K, rtol=0, atol=tol)
        np.testing.assert_allclose(ca.D, cb.D, rtol=0, atol=tol)
    np.testing.assert_allclose(a.R, b.R, rtol=0, atol=tol)
    np.testing.assert_allclose(a.T, b.T, rtol=0, atol=tol)


def _points(rng):
    return np.column_stack([rng.uniform(-0.5, 0.5, (6, 2)), rng.uniform(1.0, 3.0, 6)])


def _save_load(rig, fmt, tmp_path):
    if fmt == "ros":
        save_rig(rig, tmp_path / "l.yaml", "ros", right_path=tmp_path / "r.yaml")
        return load_rig(tmp_path / "l.yaml", tmp_path / "r.yaml")
    path = tmp_path / ("rig.xml" if fmt == "opencv-xml" else "rig.yaml")
    save_rig(rig, path, "opencv" if fmt.startswith("opencv") else fmt)
    return load_rig(path)


@pytest.mark.parametrize("name", ["aqua9_1600x1200", "paper_640x480", "wide6_1280x720"])
@pytest.mark.parametrize("fmt", ["opencv", "opencv-xml", "ros", "kalibr"])
def test_round_trip_keeps_parameters_and_triangulations(name, fmt, tmp_path, rng):
    rig = load_rig(CALIB / f"{name}.yaml")
    back = _save_load(rig, fmt, tmp_path)
    _same_parameters(rig, back)
    P = _points(rng)
    left, right = project_stereo(rig, P)
    np.testing.assert_allclose(triangulate(back, left, right).P_cam, triangulate(rig, left, right).P_cam, atol=1e-9)


@pytest.mark.parametrize("name", ["aqua9_1600x1200", "paper_640x480", "wide6_1280x720"])
def test_shipped_formats_agree(name):
    a = load_rig(CALIB / f"{name}.yaml")
    _same_parameters(a, load_rig(CALIB / f"{name}_left.ros.yaml", CALIB / f"{name}_right.ros.yaml"))
    _same_parameters(a, load_rig(CALIB / f"{name}.kalibr.yaml"))


def test_detect_format():
    assert detect_format(CALIB / "paper_640x480.yaml") == "opencv"
    assert detect_format(CALIB / "paper_640x480.kalibr.yaml") == "kalibr"
    assert detect_format(CALIB / "paper_640x480_left.ros.yaml") == "ros"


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
    _same_parameters(rig, paper_rig)


def test_cameramatrix_naming(tmp_path, paper_rig):
    import cv2

    fs = cv2.FileStorage(str(tmp_path / "c.yaml"), cv2.FILE_STORAGE_WRITE)
    for k, v in (("cameraMatrix1", paper_rig.left.K), ("distCoeffs1", paper_rig.left.D_short),
                 ("cameraMatrix2", paper_rig.right.K), ("distCoeffs2", paper_rig.right.D_short),
                 ("R", paper_rig.R), ("T", paper_rig.T)):  # fmt: skip
        fs.write(k, v)
    fs.write("size", np.array([[640, 480]], dtype=np.float64))
    fs.release()
    _same_parameters(load_rig(tmp_path / "c.yaml"), paper_rig)


# ---- malformed files: each names its field -------------------------------------------------


def _edit_opencv(tmp_path, old, new):
    text = (CALIB / "paper_640x480.yaml").read_text()
    assert old in text
    path = tmp_path / "bad.yaml"
    path.write_text(text.replace(old, new, 1))
    return path


def _edit_yaml(tmp_path, src, edit, name="bad.yaml"):
    doc = yaml.safe_load((CALIB / src).read_text())
    edit(doc)
    path = tmp_path / name
    path.write_text(yaml.safe_dump(doc))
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


def _set_T(doc, T):
    doc["cam1"]["T_cn_cnm1"] = [[1, 0, 0, T[0]], [0, 1, 0, T[1]], [0, 0, 1, T[2]], [0, 0, 0, 1]]


KALIBR_CASES = {
    "zero baseline": (lambda d: _set_T(d, (0, 0, 0)), "cam1.T_cn_cnm1", "zero baseline"),
    "vertical baseline": (lambda d: _set_T(d, (0, -0.09, 0)), "cam1.T_cn_cnm1", "vertical"),
    "non-orthonormal R": (lambda d: d["cam1"]["T_cn_cnm1"][0].__setitem__(0, 1.2), "cam1.T_cn_cnm1", "not a rotation"),
    "non-finite value": (lambda d: d["cam0"]["intrinsics"].__setitem__(0, float("nan")), "cam0.intrinsics", "non-finite"),
    "wrong length": (lambda d: d["cam0"].__setitem__("intrinsics", [464.0, 465.0, 320.0]), "cam0.intrinsics", "expected 4"),
    "unknown camera model": (lambda d: d["cam1"].__setitem__("camera_model", "omni"), "cam1.camera_model", "omni"),
    "unknown distortion model": (lambda d: d["cam0"].__setitem__("distortion_model", "fov"), "cam0.distortion_model", "fov"),
    "missing resolution": (lambda d: d["cam1"].pop("resolution"), "cam1.resolution", "missing"),
    "mono camchain": (lambda d: d.pop("cam1"), "cam1", "not a stereo rig"),
}  # fmt: skip


@pytest.mark.parametrize("case", KALIBR_CASES)
def test_malformed_kalibr_names_field(case, tmp_path):
    edit, field, match = KALIBR_CASES[case]
    path = _edit_yaml(tmp_path, "paper_640x480.kalibr.yaml", edit)
    with pytest.raises(CalibrationError, match=match) as info:
        load_rig(path)
    assert info.value.field == field and info.value.source == str(path)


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
    bad = _edit_yaml(tmp_path, (left if side == "left" else right).name, edit)
    paths = (bad, right) if side == "left" else (left, bad)
    with pytest.raises(CalibrationError) as info:
        load_rig(*paths)
    assert info.value.field == field and info.value.source == str(bad)


def test_unreadable_and_unrecognised_files(tmp_path):
    with pytest.raises(CalibrationError, match="cannot read"):
        load_rig(tmp_path / "nope.yaml")
    (tmp_path / "x.yaml").write_text("foo: 1\nbar: [1, 2]\n")
    with pytest.raises(CalibrationError, match="unrecognised calibration format"):
        load_rig(tmp_path / "x.yaml")
    (tmp_path / "y.yaml").write_text("cam0: [unclosed\n")
    with pytest.raises(CalibrationError, match="not valid YAML"):
        load_rig(tmp_path / "y.yaml")
    with pytest.raises(CalibrationError, match="right camera's file"):
        load_rig(CALIB / "paper_640x480_left.ros.yaml")


def test_writers_refuse_what_the_format_cannot_hold(tmp_path, paper_rig):
    from f2f_track import Camera

    cam = Camera(paper_rig.left.K, [-0.28, 0.09, 0, 0, 0.01], paper_rig.size)
    rig = StereoRig(cam, cam, paper_rig.R, paper_rig.T)
    with pytest.raises(CalibrationError, match="k1, k2, p1, p2"):
        save_rig(rig, tmp_path / "k.yaml", "kalibr")
    with pytest.raises(ValueError, match="format must be one of"):
        save_rig(rig, tmp_path / "k.yaml", "matlab")


# ---- real underwater calibrations (../shared) --------------------------------------------

REAL = {
    "irvlab_aqua_front_stereo_camchain.yaml": 0.0904,
    "irvlab_hydroeye_zedm_camchain.yaml": 0.0631,
    "irvlab_zedm_pool_2024-06-16_camchain.yaml": 0.0630,
}


@pytest.mark.parametrize(("name", "baseline_m"), REAL.items())
def test_real_kalibr_rigs(shared_calib, name, baseline_m, rng):
    rig = load_rig(shared_calib / name)
    assert rig.baseline_m == pytest.approx(baseline_m, abs=5e-4)
    P = _points(rng) * [0.5, 0.3, 1.0]
    left, right = project_stereo(rig, P)
    pts = triangulate(rig, left, right)
    assert pts.valid.all()
    np.testing.assert_allclose(pts.P_cam, P, atol=1e-9)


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
    P = _points(rng)
    np.testing.assert_allclose(triangulate(rig, *project_stereo(rig, P)).P_cam, P, atol=1e-9)
    back = _save_load(rig, "ros", tmp_path)
    _same_parameters(rig, back)


def test_real_mono_camchain_is_rejected(shared_calib):
    with pytest.raises(CalibrationError, match="not a stereo rig"):
        load_rig(shared_calib / "irvlab_loco_left_mono_camchain.yaml")


def test_real_files_are_not_modified(shared_calib, tmp_path):
    copy = tmp_path / "c.yaml"
    shutil.copy(shared_calib / "irvlab_hydroeye_zedm_camchain.yaml", copy)
    load_rig(copy)
    assert copy.read_bytes() == (shared_calib / "irvlab_hydroeye_zedm_camchain.yaml").read_bytes()
