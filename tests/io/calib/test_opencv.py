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


def _opencv_text(rig, extra="", drop=()):
    """A FileStorage YAML of ``rig`` with plain lists of numbers (as hand-written files have)."""
    fields = {"image_width": rig.size[0], "image_height": rig.size[1],
              "M1": rig.left.K.ravel(), "D1": rig.left.D_short, "M2": rig.right.K.ravel(),
              "D2": rig.right.D_short, "R": rig.R.ravel(), "T": rig.T}  # fmt: skip
    lines = ["%YAML:1.0"]
    for k, v in fields.items():
        if k in drop:
            continue
        lines.append(f"{k}: {v}" if np.ndim(v) == 0 else f"{k}: [{', '.join(repr(float(x)) for x in v)}]")
    return "\n".join(lines) + "\n" + extra


def test_plain_lists_of_numbers_and_integers_are_matrices(tmp_path, paper_rig):
    path = tmp_path / "lists.yaml"
    path.write_text(_opencv_text(paper_rig))
    same_parameters(load_rig(path), paper_rig, tol=1e-12)
    K = paper_rig.left.K
    ints = f"M1: [{int(K[0, 0])}, 0, {float(K[0, 2])!r}, 0, {int(K[1, 1])}, {float(K[1, 2])!r}, 0, 0, 1]"
    text = "\n".join(ints if ln.startswith("M1:") else ln for ln in _opencv_text(paper_rig).splitlines())
    path.write_text(text + "\n")
    assert load_rig(path).left.K[2, 2] == 1.0 and load_rig(path).left.K[0, 0] == int(K[0, 0])
    path.write_text(_opencv_text(paper_rig).replace("R: [", "R: [\"one\", "))
    with pytest.raises(CalibrationError, match="expected an !!opencv-matrix or a list of numbers") as err:
        load_rig(path)
    assert err.value.field == "R"


@pytest.mark.parametrize(("edit", "field"), [
    (lambda t: t.replace("T: [", "T: [1.0, "), "T"),
    (lambda t: t.replace("R: [", "R: [1.0, "), "R"),
    (lambda t: t.replace("M2: [", "M2: [-"), "M2"),
    (lambda t: t.replace("D2: [", "D2: [0.1, 0.2, "), "D2"),
    (lambda t: t.replace("image_width: 640", "image_width: 0"), "image_width"),
    (lambda t: "\n".join(ln for ln in t.splitlines() if not ln.startswith("T:")), "T"),
    (lambda t: "\n".join(ln for ln in t.splitlines() if not ln.startswith("M2:")), "M2"),
])  # fmt: skip
def test_a_bad_or_missing_opencv_field_is_named_with_its_file(tmp_path, paper_rig, edit, field):
    path = tmp_path / "bad.yaml"
    path.write_text(edit(_opencv_text(paper_rig)) + "\n")
    with pytest.raises(CalibrationError) as err:
        load_rig(path)
    assert err.value.source == str(path) and err.value.field == field, str(err.value)


def test_a_two_file_calibration_names_both_files_and_a_null_entry_is_absent(tmp_path, paper_rig):
    text = _opencv_text(paper_rig)
    intr, extr = tmp_path / "intrinsics.yml", tmp_path / "extrinsics.yml"
    intr.write_text("\n".join(ln for ln in text.splitlines() if not ln.startswith(("R:", "T:"))) + "\n")
    extr.write_text("%YAML:1.0\n" + "\n".join(ln for ln in text.splitlines() if ln.startswith(("R:", "T:"))) + "\n")
    with pytest.raises(CalibrationError) as err:
        load_rig(intr)
    assert err.value.source == str(intr) and err.value.field == "R"
    extr.write_text(extr.read_text().replace("T: [", "T: [9.0, "))
    with pytest.raises(CalibrationError) as err:
        load_rig(intr, extr)
    assert err.value.source == f"{intr} + {extr}" and err.value.field == "T"
    text_null = text.replace("M2: [", "K2: [").rstrip("\n") + "\nM2: null\n"  # M2 null, K2 given: K2 is used
    path = tmp_path / "null.yaml"
    path.write_text(text_null)
    np.testing.assert_array_equal(load_rig(path).right.K, paper_rig.right.K)


@pytest.mark.parametrize("name", ["size", "imageSize", "image_size"])
def test_the_image_size_under_each_of_its_names(tmp_path, paper_rig, name):
    path = tmp_path / "sized.yaml"
    path.write_text(_opencv_text(paper_rig, extra=f"{name}: [640, 480]\n", drop=("image_width", "image_height")))
    assert load_rig(path).size == (640, 480)


def test_a_saved_file_holds_the_rigs_rectification(tmp_path, strong_rig):
    import cv2

    from f2f_track.io import save_rig

    path = tmp_path / "rig.yaml"
    save_rig(strong_rig, path)
    fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_READ)
    for name in ("R1", "R2", "P1", "P2"):
        np.testing.assert_allclose(fs.getNode(name).mat(), getattr(strong_rig.rectification, name), atol=1e-12)
    fs.release()


def test_a_truncated_filestorage_says_what_opencv_said(tmp_path):
    path = tmp_path / "cut.yaml"
    path.write_text("%YAML:1.0\nM1: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 500., 0., 3")
    with pytest.raises(CalibrationError, match="OpenCV cannot parse it") as err:
        load_rig(path)
    assert err.value.source == str(path) and not str(err.value).endswith("None")
