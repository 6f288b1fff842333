"""ORB-SLAM2/3 settings and DSO-style calibrations: the files underwater SLAM users have."""

from __future__ import annotations

import numpy as np
import pytest

from f2f_track.errors import CalibrationError
from f2f_track.io import load_rig


def test_dso_relative_intrinsics_match_the_same_rigs_kalibr_like_files(shared_calib):
    rig = load_rig(shared_calib / "dss_tara" / "camera0.txt")
    assert rig.left.K[0, 0] == pytest.approx(722.6491712, abs=1e-3) and rig.left.K[0, 2] == pytest.approx(344.7175, abs=1e-3)
    assert rig.right.K[1, 2] == pytest.approx(219.36, abs=1e-2) and rig.T[0] == pytest.approx(-0.06143, abs=1e-4)
    aqua = load_rig(shared_calib / "sos_slam_aqua")
    assert aqua.size == (800, 600) and np.allclose(aqua.T, [-0.0916, 0, 0]) and not aqua.left.D.any()


def _camera_line(cam, relative: bool) -> str:
    K, (w, h) = cam.K, cam.size
    fx, fy, cx, cy = K[0, 0], K[1, 1], K[0, 2], K[1, 2]
    if relative:
        fx, fy, cx, cy = fx / w, fy / h, (cx + 0.5) / w, (cy + 0.5) / h
    if cam.model == "equidistant":
        name, extra = "EquiDistant", cam.D[:4]
    elif cam.D.any():
        name, extra = "RadTan", cam.D[:4]
    else:
        name, extra = "Pinhole", [0.0]
    return " ".join([name, *(repr(float(v)) for v in (fx, fy, cx, cy, *extra))])


def _write_dso(folder, rig, relative=True, extrinsics="calib.yaml", size_line=None):
    folder.mkdir(exist_ok=True)
    for n, cam in enumerate((rig.left, rig.right)):
        size = size_line or f"{cam.size[0]} {cam.size[1]}"
        (folder / f"camera{n}.txt").write_text(f"{_camera_line(cam, relative)}\n{size}\ncrop\n{size}\n")
    M = rig.camL2camR.ravel().tolist()
    if extrinsics == "calib.yaml":
        (folder / "calib.yaml").write_text(f"T_cam1_cam0: {M}\n")
    else:
        (folder / "T_stereo.yaml").write_text(f"T_stereo:\n  rows: 4\n  cols: 4\n  data: {M}\n")
    return folder


@pytest.mark.parametrize("relative", [True, False])
@pytest.mark.parametrize("rig_name", ["strong_rig", "fisheye_rig"])
def test_a_dso_folder_round_trips_every_parameter(tmp_path, request, rig_name, relative):
    from .helpers import same_parameters

    rig = request.getfixturevalue(rig_name)
    back = load_rig(_write_dso(tmp_path / "dso", rig, relative))
    same_parameters(back, rig, tol=1e-9)
    assert back.left.model == rig.left.model


def test_dso_pinhole_cameras_and_stereo_dsos_extrinsics_file(tmp_path, paper_rig):
    from f2f_track import Camera, StereoRig

    from .helpers import same_parameters

    pin = Camera(paper_rig.left.K, [0, 0, 0, 0], paper_rig.size)
    rig = StereoRig(pin, Camera(paper_rig.right.K, [0, 0, 0, 0], paper_rig.size), paper_rig.R, paper_rig.T)
    folder = _write_dso(tmp_path / "sdso", rig, relative=False, extrinsics="T_stereo.yaml", size_line="640 480 # px")
    same_parameters(load_rig(folder / "camera0.txt"), rig, tol=1e-9)
    (folder / "camera0.txt").write_text((folder / "camera0.txt").read_text().replace(" 0.0\n", " 0.3\n", 1))
    with pytest.raises(CalibrationError, match=r"camera0.txt.*'line 1': FOV distortion"):
        load_rig(folder)


@pytest.mark.parametrize(("cx", "cy"), [(1.5, 0.9), (0.9, 1.5), (0.5, 1.0)])
def test_a_principal_point_is_relative_only_where_both_coordinates_are_below_one(tmp_path, cx, cy):
    folder = tmp_path / "dso"
    folder.mkdir()
    for n in (0, 1):
        (folder / f"camera{n}.txt").write_text(f"Pinhole 500 500 {cx} {cy} 0\n640 480\n")
    (folder / "calib.yaml").write_text("T_cam1_cam0: [1, 0, 0, -0.1, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n")
    rig = load_rig(folder)
    assert (rig.left.K[0, 2], rig.left.K[1, 2], rig.left.K[0, 0]) == (cx, cy, 500.0)  # absolute pixels


def test_a_camera_file_named_otherwise_is_read_with_its_pair(tmp_path, strong_rig):
    folder = _write_dso(tmp_path / "dso", strong_rig)
    (folder / "camera0.txt").rename(folder / "left.txt")
    (folder / "camera1.txt").rename(folder / "right.txt")
    assert load_rig(folder / "left.txt", folder / "right.txt") == load_rig(_write_dso(tmp_path / "again", strong_rig))


@pytest.mark.parametrize(("edit", "where", "field"), [
    (lambda f: (f / "camera0.txt").write_text("RadTan -500 500 320 240 0 0 0 0\n640 480\n"), "camera0.txt", "line 1"),
    (lambda f: (f / "camera1.txt").write_text("RadTan 500 500 320 240 0 0 0 0\n0 480\n"), "camera1.txt", "line 2"),
    (lambda f: (f / "camera0.txt").write_text("RadTan 500 500 320 240 0 nan 0 0\n640 480\n"), "camera0.txt", "line 1"),
    (lambda f: (f / "calib.yaml").write_text("T_cam1_cam0: [1, 0, 0, -0.1, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 1, 1]\n"),
     "calib.yaml", "T_cam1_cam0"),
    (lambda f: (f / "calib.yaml").write_text("T_cam1_cam0: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n"),
     "calib.yaml", "T_cam1_cam0"),
    (lambda f: (f / "calib.yaml").write_text("T_cam1_cam0: [1, 0.1, 0, -0.1, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n"),
     "calib.yaml", "T_cam1_cam0"),
    (lambda f: (f / "calib.yaml").write_text("T_cam1_cam0: [1, 0, 0\n"), "calib.yaml", None),
])  # fmt: skip
def test_a_bad_dso_value_is_refused_naming_the_file_and_its_line_or_key(tmp_path, paper_rig, edit, where, field):
    folder = _write_dso(tmp_path / "dso", paper_rig, relative=False)
    edit(folder)
    with pytest.raises(CalibrationError) as err:
        load_rig(folder)
    assert err.value.source == str(folder / where) and err.value.field == field, str(err.value)


def test_a_dso_camera_file_is_recognised_by_its_first_line_only():
    from f2f_track.io.calib.dso import looks_like_dso

    assert looks_like_dso("RadTan 500 500 320 240 0 0 0 0\n640 480\n")
    assert looks_like_dso("\n  pinhole 0.5 0.6 0.5 0.5 0\n640 480\n")
    assert not looks_like_dso("640 480\nRadTan 500 500 320 240 0 0 0 0\n")
    assert looks_like_dso("RadTan\n")  # the name alone is enough
    assert not looks_like_dso("%YAML:1.0\nRadTan: 1\n")
    assert not looks_like_dso("")
