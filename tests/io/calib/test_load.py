"""Calibration files: detection, round trips through all three formats, malformed files, real rigs."""

import shutil
import time

import numpy as np
import pytest

from f2f_track import CalibrationError, StereoRig, triangulate
from f2f_track.io import load_rig, save_rig
from f2f_track.io.calib import detect_format
from f2f_track.sim.frames import project_stereo

from ...conftest import CALIB
from .helpers import points, same_parameters, save_load


@pytest.mark.parametrize("name", ["aqua9_1600x1200", "paper_640x480", "wide6_1280x720"])
@pytest.mark.parametrize("fmt", ["opencv", "opencv-xml", "ros", "kalibr"])
def test_round_trip_keeps_parameters_and_triangulations(name, fmt, tmp_path, rng):
    rig = load_rig(CALIB / f"{name}.yaml")
    back = save_load(rig, fmt, tmp_path)
    same_parameters(rig, back)
    P = points(rng)
    left, right = project_stereo(rig, P)
    np.testing.assert_allclose(triangulate(back, left, right).P_cam, triangulate(rig, left, right).P_cam, atol=1e-9)


@pytest.mark.parametrize("name", ["aqua9_1600x1200", "paper_640x480", "wide6_1280x720"])
def test_shipped_formats_agree(name):
    a = load_rig(CALIB / f"{name}.yaml")
    same_parameters(a, load_rig(CALIB / f"{name}_left.ros.yaml", CALIB / f"{name}_right.ros.yaml"))
    same_parameters(a, load_rig(CALIB / f"{name}.kalibr.yaml"))


def test_detect_format():
    assert detect_format(CALIB / "paper_640x480.yaml") == "opencv"
    assert detect_format(CALIB / "paper_640x480.kalibr.yaml") == "kalibr"
    assert detect_format(CALIB / "paper_640x480_left.ros.yaml") == "ros"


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


def test_real_files_are_not_modified(shared_calib, tmp_path):
    copy = tmp_path / "c.yaml"
    shutil.copy(shared_calib / "irvlab_hydroeye_zedm_camchain.yaml", copy)
    load_rig(copy)
    assert copy.read_bytes() == (shared_calib / "irvlab_hydroeye_zedm_camchain.yaml").read_bytes()


OCV = (CALIB / "paper_640x480.yaml").read_text()


KAL = (CALIB / "paper_640x480.kalibr.yaml").read_text()


BASE_ROW0 = "  - [0.9993500782129019, -0.02017516535521993, -0.029872794960571044, -0.09077109162652443]"


BASE_ROW1 = "  - [0.01981520867313484, 0.9997280327290913, -0.01229707611024401, 0.004084699123193599]"


BASE_ROW2 = "  - [0.030112766081961107, 0.011697148306768853, 0.9994780628109766, 0.004992410039458843]"


ROLL_90 = "  - [0.0, -1.0, 0.0, -0.09]\n  - [1.0, 0.0, 0.0, 0.0]\n  - [0.0, 0.0, 1.0, 0.0]"


@pytest.mark.parametrize(
    ("text", "match"),
    [
        (OCV[:300], r"OpenCV cannot parse it"),  # truncated mid-matrix: an error of ours, not OpenCV's SystemError
        (OCV[: len(OCV) // 2], r"field 'T'"),
        (OCV.replace("dt: d", "dt: u", 1), r"field 'M1': !!opencv-matrix of type dt: 'u'"),
        (OCV.replace("464.,", ".inf,", 1), r"field 'M1': contains non-finite values"),
        (OCV.replace("464.,", "9" * 400 + ".,", 1), r"field 'M1': contains non-finite values"),
        (OCV.replace("image_width: 640", "image_width: 100000000000"), r"field 'image_width': image size"),
        (KAL.replace("intrinsics: [464.0", "intrinsics: [" + "9" * 400), r"field 'cam0.intrinsics': expected numbers"),
        (KAL.replace("intrinsics: [464.0", "intrinsics: [true"), r"field 'cam0.intrinsics': expected numbers"),
        (KAL.replace("intrinsics: [464.0, 465.40000000000003", "intrinsics: [1e308, 1e308"),
         r"field 'cam0.intrinsics': focal lengths fx=1e\+308"),
        (KAL.replace("intrinsics: [464.0, 465.40000000000003", "intrinsics: [1e-300, 1e-300"),
         r"field 'cam0.intrinsics': focal lengths fx=1e-300"),
        (KAL.replace("-0.09077109162652443]", ".inf]"), r"field 'cam1.T_cn_cnm1': contains non-finite"),
        (KAL.replace("-0.09077109162652443]", "-1e30]"), r"field 'cam1.T_cn_cnm1': baseline \|T\| = 1e\+30 m"),
        (KAL.replace("resolution: [640, 480]", "resolution: [1e308, 480]", 1), r"field 'cam0.resolution'"),
        (KAL.replace("intrinsics: [464.0, 465.40000000000003, 315.7", "intrinsics: [464.0, 465.4, 90000.0"),
         r"principal point \(90000, 235.7\) px is far outside"),
        (KAL.replace(f"{BASE_ROW0}\n{BASE_ROW1}\n{BASE_ROW2}", ROLL_90),
         r"field 'cam1.T_cn_cnm1': the cameras are turned 90.0 deg"),
    ],
)  # fmt: skip
def test_each_bad_file_is_a_calibration_error_naming_file_and_field(tmp_path, text, match):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    t0 = time.perf_counter()
    with pytest.raises(CalibrationError, match=match) as info:
        load_rig(path)
    assert "bad.yaml" in str(info.value) and time.perf_counter() - t0 < 1.0


def test_an_xml_filestorage_is_recognised_with_or_without_its_declaration(tmp_path, paper_rig):
    """Recognised as OpenCV's, so what OpenCV says about it is the error (it reads XML only from
    a declaration at the very start)."""
    from f2f_track.io import save_rig

    save_rig(paper_rig, tmp_path / "rig.xml")
    text = (tmp_path / "rig.xml").read_text()
    assert text.startswith("<?xml")
    bare = tmp_path / "bare.xml"
    bare.write_text(text.split("?>", 1)[1].lstrip())  # no declaration
    assert bare.read_text().startswith("<opencv_storage>")
    assert detect_format(bare) == "opencv"
    with pytest.raises(CalibrationError, match="OpenCV cannot parse it") as err:  # OpenCV needs the declaration
        load_rig(bare)
    assert err.value.source == str(bare)
    padded = tmp_path / "padded.xml"
    padded.write_text("\n \n" + text)  # blank lines before the declaration
    assert detect_format(padded) == "opencv"
    with pytest.raises(CalibrationError, match="OpenCV cannot parse it"):  # OpenCV reads it as YAML
        load_rig(padded)


def test_a_filestorage_yaml_without_its_header_is_recognised_by_its_matrices(tmp_path, paper_rig):
    from f2f_track.io import save_rig

    save_rig(paper_rig, tmp_path / "rig.yaml")
    text = (tmp_path / "rig.yaml").read_text()
    headless = tmp_path / "headless.yaml"
    headless.write_text(text.split("\n", 1)[1])
    assert not headless.read_text().startswith("%YAML") and "!!opencv-matrix" in headless.read_text()
    assert detect_format(headless) == "opencv"


def test_a_camchain_takes_no_second_file(tmp_path):
    with pytest.raises(CalibrationError, match="Kalibr camchain holds both cameras"):
        load_rig(CALIB / "paper_640x480.kalibr.yaml", CALIB / "paper_640x480.kalibr.yaml")
