"""Calibration files: detection, round trips through all three formats, malformed files, real rigs."""


import numpy as np
import pytest

from f2f_track import CalibrationError, triangulate
from f2f_track.io import load_rig
from f2f_track.sim.frames import project_stereo

from ...conftest import CALIB
from .helpers import edit_yaml, points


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
    path = edit_yaml(tmp_path, "paper_640x480.kalibr.yaml", edit)
    with pytest.raises(CalibrationError, match=match) as info:
        load_rig(path)
    assert info.value.field == field and info.value.source == str(path)


REAL = {
    "irvlab_aqua_front_stereo_camchain.yaml": 0.0904,
    "irvlab_hydroeye_zedm_camchain.yaml": 0.0631,
    "irvlab_zedm_pool_2024-06-16_camchain.yaml": 0.0630,
}


@pytest.mark.parametrize(("name", "baseline_m"), REAL.items())
def test_real_kalibr_rigs(shared_calib, name, baseline_m, rng):
    rig = load_rig(shared_calib / name)
    assert rig.baseline_m == pytest.approx(baseline_m, abs=5e-4)
    P = points(rng) * [0.5, 0.3, 1.0]
    left, right = project_stereo(rig, P)
    pts = triangulate(rig, left, right)
    assert pts.valid.all()
    np.testing.assert_allclose(pts.P_cam, P, atol=1e-9)


def test_real_mono_camchain_is_rejected(shared_calib):
    with pytest.raises(CalibrationError, match="not a stereo rig"):
        load_rig(shared_calib / "irvlab_loco_left_mono_camchain.yaml")


KAL = (CALIB / "paper_640x480.kalibr.yaml").read_text()


@pytest.mark.parametrize("prefix", ["%YAML 1.2\n---\n", "---\n", "# not an !!opencv-matrix\n"])
def test_a_kalibr_file_with_a_header_or_a_comment_still_loads(tmp_path, prefix):
    path = tmp_path / "camchain.yaml"
    path.write_text(prefix + KAL)
    assert load_rig(path) == load_rig(CALIB / "paper_640x480.kalibr.yaml")


@pytest.mark.parametrize(("edit", "field", "match"), [
    (lambda d: d["cam1"].__setitem__("resolution", [640, 480, 3]), "cam1.resolution", r"expected .*2"),
    (lambda d: d["cam1"].__setitem__("T_cn_cnm1", [[1, 0, 0, -0.1], [0, 1, 0, 0], [0, 0, 1, 0]]), "cam1.T_cn_cnm1",
     r"expected .*4, 4"),
    (lambda d: d["cam0"].__setitem__("intrinsics", [-464.0, 465.0, 320.0, 240.0]), "cam0.intrinsics", "positive"),
    (lambda d: d["cam0"].__setitem__("resolution", [0, 480]), "cam0.resolution", "whole pixels"),
])  # fmt: skip
def test_each_bad_camchain_value_is_named_with_its_path(tmp_path, edit, field, match):
    path = edit_yaml(tmp_path, "paper_640x480.kalibr.yaml", edit)
    with pytest.raises(CalibrationError, match=match) as info:
        load_rig(path)
    assert info.value.field == field and info.value.source == str(path)


def test_a_saved_camchain_is_kalibrs_layout(tmp_path, paper_rig):
    import yaml

    from f2f_track.io import save_rig

    path = tmp_path / "camchain.yaml"
    save_rig(paper_rig, path, "kalibr")
    doc = yaml.safe_load(path.read_text())
    assert doc["cam0"]["cam_overlaps"] == [1] and doc["cam1"]["cam_overlaps"] == [0]
    np.testing.assert_allclose(doc["cam1"]["T_cn_cnm1"], paper_rig.camL2camR, atol=0)
    assert list(doc["cam1"])[0] == "T_cn_cnm1"  # Kalibr writes the transform first
