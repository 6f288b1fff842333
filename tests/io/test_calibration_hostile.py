"""Malformed, hostile and physically impossible calibrations: every one a CalibrationError
naming the file and the field, within a second; nothing else raised (no SystemError from OpenCV,
no OverflowError), and a real rig's file with a YAML 1.2 header or a comment still loads.
"""

import time

import pytest

from f2f_track import CalibrationError
from f2f_track.io import load_rig

from ..conftest import CALIB

OCV = (CALIB / "paper_640x480.yaml").read_text()
KAL = (CALIB / "paper_640x480.kalibr.yaml").read_text()
BASE_ROW0 = "  - [0.9993500782129019, -0.02017516535521993, -0.029872794960571044, -0.09077109162652443]"
BASE_ROW1 = "  - [0.01981520867313484, 0.9997280327290913, -0.01229707611024401, 0.004084699123193599]"
BASE_ROW2 = "  - [0.030112766081961107, 0.011697148306768853, 0.9994780628109766, 0.004992410039458843]"
ROLL_90 = "  - [0.0, -1.0, 0.0, -0.09]\n  - [1.0, 0.0, 0.0, 0.0]\n  - [0.0, 0.0, 1.0, 0.0]"


@pytest.mark.parametrize(
    ("text", "match"),
    [
        (OCV[:300], r"OpenCV cannot parse it"),  # truncated mid-matrix (was SystemError)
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


@pytest.mark.parametrize("prefix", ["%YAML 1.2\n---\n", "---\n", "# not an !!opencv-matrix\n"])
def test_a_kalibr_file_with_a_header_or_a_comment_still_loads(tmp_path, prefix):
    path = tmp_path / "camchain.yaml"
    path.write_text(prefix + KAL)
    assert load_rig(path) == load_rig(CALIB / "paper_640x480.kalibr.yaml")
