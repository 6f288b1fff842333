"""ORB-SLAM2/3 settings and DSO-style calibrations: the files underwater SLAM users have."""

from __future__ import annotations

import numpy as np
import pytest

from f2f_track.errors import CalibrationError
from f2f_track.io import load_rig

from ...conftest import CALIB
from .helpers import same_parameters


def _rot_deg(R) -> float:
    return float(np.degrees(np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1))))


def test_orbslam3_pinhole_in_water(shared_calib):
    rig = load_rig(shared_calib / "apl_orbslam3_aquarium_inwater.yaml")
    assert rig.size == (1440, 1080) and rig.left.K[0, 0] == pytest.approx(1061.90838)
    assert rig.right.K[1, 2] == pytest.approx(582.52751) and rig.left.D[0] == pytest.approx(-0.259389)
    # Stereo.T_c1_c2 is the right camera in the left's frame: camL2camR is its inverse
    assert rig.T[0] == pytest.approx(-0.0548, abs=2e-4) and np.linalg.norm(rig.T) == pytest.approx(0.0551, rel=0.01)


def test_orbslam3_rectified_and_orbslam2_without_raw_cameras(shared_calib):
    rig = load_rig(shared_calib / "gidobot_orbslam3_UW_lizard_island_rectified.yaml")
    assert rig.size == (1355, 1002) and np.allclose(rig.R, np.eye(3)) and np.allclose(rig.T, [-0.14182, 0, 0])
    kitti = load_rig(shared_calib / "orbslam2_stereo_KITTI00-02.yaml")
    assert np.allclose(kitti.T, [-386.1448 / 718.856, 0, 0]) and not kitti.left.D.any()


def test_orbslam2_and_sos_slam_files_of_one_rig_agree(shared_calib):
    """EuRoC's rig in two formats: ORB-SLAM2's rectification-based file and SOS-SLAM's DSO text."""
    a = load_rig(shared_calib / "orbslam2_stereo_EuRoC.yaml")
    b = load_rig(shared_calib / "sos_slam_euroc")
    for ca, cb in ((a.left, b.left), (a.right, b.right)):
        np.testing.assert_allclose(ca.K, cb.K, atol=0.02)  # DSO's relative intrinsics: 9 digits
        np.testing.assert_allclose(ca.D[:4], cb.D[:4], atol=1e-8)
    assert _rot_deg(a.R.T @ b.R) < 0.05 and np.abs(a.T - b.T).max() < 5e-4 and a.size == b.size == (752, 480)


def test_malformed_slam_calibrations_name_file_and_field(tmp_path):
    orb = tmp_path / "orb.yaml"
    orb.write_text("%YAML:1.0\nCamera.fx: 500.0\nCamera.fy: 500.0\nCamera.cx: 320.0\nCamera.cy: 240.0\n"
                   "Camera.width: 640\nCamera.height: 480\n")  # fmt: skip
    with pytest.raises(CalibrationError, match=r"orb.yaml.*'Camera.bf'"):
        load_rig(orb)
    orb.write_text(orb.read_text() + "Camera.bf: 45.0\nCamera.k1: -0.2\n")
    with pytest.raises(CalibrationError, match=r"'Camera.k1'.*rectified"):
        load_rig(orb)
    orb.write_text(orb.read_text().replace("Camera.k1: -0.2\n", ""))
    assert load_rig(orb).T[0] == pytest.approx(-0.09)
    dso = tmp_path / "dso"
    dso.mkdir()
    (dso / "camera0.txt").write_text("RadTan 500 500 320 240 0.1 0.0 0.0\n640 480\ncrop\n640 480\n")
    (dso / "camera1.txt").write_text("Pinhole 500 500 320 240 0\n640 480\n")
    with pytest.raises(CalibrationError, match=r"camera0.txt.*'line 1': RadTan takes 8 numbers, got 7"):
        load_rig(dso)
    (dso / "camera0.txt").write_text("Pinhole 500 500 320 240 0\n640 480\n")
    with pytest.raises(CalibrationError, match="no stereo extrinsics"):
        load_rig(dso)
    (dso / "calib.yaml").write_text("T_cam1_cam0: [1, 0, 0, -0.1, 0, 1, 0, 0, 0, 0, 1, 0]\n")
    with pytest.raises(CalibrationError, match=r"calib.yaml.*'T_cam1_cam0': expected 16 numbers"):
        load_rig(dso)
    (dso / "calib.yaml").write_text("T_cam1_cam0: [1, 0, 0, -0.1, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n")
    assert load_rig(dso / "camera0.txt").T[0] == pytest.approx(-0.1)


def _orbslam3_text(rig, kannala: bool = False) -> str:
    """An ORB-SLAM3 (File.version 1.0) settings file of ``rig``, as ORB-SLAM3's examples write it:
    ``Stereo.T_c1_c2`` is the right camera's pose in the left's frame, the inverse of camL2camR."""
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = rig.R, rig.T
    c1_c2 = np.linalg.inv(T)
    lines = ['%YAML:1.0', 'File.version: "1.0"', f'Camera.type: "{"KannalaBrandt8" if kannala else "PinHole"}"',
             f"Camera.width: {rig.size[0]}", f"Camera.height: {rig.size[1]}"]  # fmt: skip
    names = ("k1", "k2", "k3", "k4") if kannala else ("k1", "k2", "p1", "p2", "k3")
    for n, cam in ((1, rig.left), (2, rig.right)):
        K = cam.K
        lines += [f"Camera{n}.fx: {float(K[0, 0])!r}", f"Camera{n}.fy: {float(K[1, 1])!r}", f"Camera{n}.cx: {float(K[0, 2])!r}",
                  f"Camera{n}.cy: {float(K[1, 2])!r}"] + [f"Camera{n}.{k}: {float(d)!r}" for k, d in zip(names, cam.D, strict=False)]
    data = ", ".join(repr(float(x)) for x in c1_c2.ravel())
    lines += ["Stereo.T_c1_c2: !!opencv-matrix", "   rows: 4", "   cols: 4", "   dt: d", f"   data: [{data}]"]
    return "\n".join(lines) + "\n"


def test_an_orbslam3_file_gives_back_the_full_extrinsics_and_both_cameras(tmp_path, strong_rig):
    """A rig with a rectifying rotation of about 6 degrees, written as ORB-SLAM3 settings and read
    back: the whole of R and T (not only the baseline's sign or norm), and each camera."""
    path = tmp_path / "orbslam3.yaml"
    path.write_text(_orbslam3_text(strong_rig))
    rig = load_rig(path)
    np.testing.assert_allclose(rig.R, strong_rig.R, atol=1e-12)
    np.testing.assert_allclose(rig.T, strong_rig.T, atol=1e-12)
    assert _rot_deg(strong_rig.R) > 1.0 and np.abs(strong_rig.T[1:]).max() > 1e-3  # a test that can fail
    for got, want in ((rig.left, strong_rig.left), (rig.right, strong_rig.right)):
        np.testing.assert_allclose(got.K, want.K, atol=1e-12)
        np.testing.assert_allclose(got.D[:5], want.D[:5], atol=1e-12)
        assert not got.D[5:].any() and not want.D[5:].any()
    assert rig.size == strong_rig.size


def _settings(entries: dict) -> str:
    """An OpenCV FileStorage YAML of ``entries``: numbers, strings (written as given) and arrays
    (written as !!opencv-matrix, or 1-D ones as a plain list of numbers)."""
    lines = ["%YAML:1.0"]
    for key, value in entries.items():
        if isinstance(value, str):
            lines.append(f"{key}: {value}")
        elif np.ndim(value) == 0:
            lines.append(f"{key}: {float(value)!r}")
        elif np.ndim(value) == 1:
            lines.append(f"{key}: [{', '.join(repr(float(x)) for x in value)}]")
        else:
            a = np.asarray(value, dtype=float)
            lines += [f"{key}: !!opencv-matrix", f"   rows: {a.shape[0]}", f"   cols: {a.shape[1]}", "   dt: d",
                      f"   data: [{', '.join(repr(float(x)) for x in a.ravel())}]"]  # fmt: skip
    return "\n".join(lines) + "\n"


def _intrinsics(prefix: str, cam, names=()) -> dict:
    K = cam.K
    out = {f"{prefix}.fx": K[0, 0], f"{prefix}.fy": K[1, 1], f"{prefix}.cx": K[0, 2], f"{prefix}.cy": K[1, 2]}
    return out | {f"{prefix}.{n}": float(d) for n, d in zip(names, cam.D, strict=False)}


def _orbslam3(rig, kind="PinHole") -> dict:
    names = ("k1", "k2", "k3", "k4") if kind == "KannalaBrandt8" else ("k1", "k2", "p1", "p2", "k3")
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = rig.R, rig.T
    return ({"File.version": '"1.0"', "Camera.type": f'"{kind}"', "Camera.width": rig.size[0],
             "Camera.height": rig.size[1]} | _intrinsics("Camera1", rig.left, names)
            | _intrinsics("Camera2", rig.right, names) | {"Stereo.T_c1_c2": np.linalg.inv(T)})  # fmt: skip


def _orbslam2_raw(rig) -> dict:
    """EuRoC's layout: the raw cameras, their rectification (the rig's stereoRectify),
    and the rectified pinhole with ``Camera.bf``."""
    rect = rig.rectification
    R1, R2, P1, P2 = rect.R1, rect.R2, rect.P1, rect.P2
    f, b = rect.f_px, rect.baseline_m
    out = {"Camera.fx": f, "Camera.fy": f, "Camera.cx": P1[0, 2], "Camera.cy": P1[1, 2], "Camera.bf": b * f,
           "Camera.width": rig.size[0], "Camera.height": rig.size[1]}  # fmt: skip
    for side, cam, R, P in (("LEFT", rig.left, R1, P1), ("RIGHT", rig.right, R2, P2)):
        out |= {f"{side}.width": cam.size[0], f"{side}.height": cam.size[1], f"{side}.D": cam.D_short,
                f"{side}.K": cam.K, f"{side}.R": R, f"{side}.P": P}  # fmt: skip
    return out


def _write(tmp_path, entries, name="settings.yaml"):
    path = tmp_path / name
    path.write_text(_settings(entries))
    return path


@pytest.fixture(scope="module")
def k3_rig():
    """A pinhole rig with every radial-tangential coefficient ORB-SLAM3 stores non-zero (k1, k2, p1,
    p2 and k3), each different, left and right different."""
    from f2f_track import Camera, StereoRig

    base = load_rig(CALIB / "aqua9_1600x1200.yaml")
    D_left, D_right = [-0.28, 0.09, 8e-4, -6e-4, -0.012], [-0.27, 0.085, -5e-4, 7e-4, 0.015]
    return StereoRig(Camera(base.left.K, D_left, base.size), Camera(base.right.K, D_right, base.size),
                     base.R, base.T)  # fmt: skip


def test_orbslam3_pinhole_and_kannala_brandt_files_round_trip_every_parameter(tmp_path, k3_rig, fisheye_rig):
    for rig, kind in ((k3_rig, "PinHole"), (fisheye_rig, "KannalaBrandt8")):
        back = load_rig(_write(tmp_path, _orbslam3(rig, kind)))
        same_parameters(back, rig, tol=1e-12)
        assert back.left.model == rig.left.model == ("equidistant" if kind == "KannalaBrandt8" else "radtan")


def test_orbslam3_reads_a_missing_camera_type_as_pinhole_and_a_quoted_one_unquoted(tmp_path, k3_rig):
    entries = _orbslam3(k3_rig)
    del entries["Camera.type"]
    same_parameters(load_rig(_write(tmp_path, entries)), k3_rig, tol=1e-12)
    entries["Camera.type"] = "'\"PinHole\"'"  # the value itself carries the quotes
    same_parameters(load_rig(_write(tmp_path, entries)), k3_rig, tol=1e-12)
    entries["Camera.type"] = '"Fisheye"'
    with pytest.raises(CalibrationError, match="'Camera.type'.*'Fisheye'"):
        load_rig(_write(tmp_path, entries))


def test_orbslam3_radial_tangential_coefficients_left_out_are_zero(tmp_path, k3_rig):
    entries = {k: v for k, v in _orbslam3(k3_rig).items() if not k.endswith((".k3", ".p2", ".p1", ".k2"))}
    del entries["Camera2.k1"]
    rig = load_rig(_write(tmp_path, entries))
    np.testing.assert_array_equal(rig.left.D, [k3_rig.left.D[0]] + [0.0] * 13)
    assert not rig.right.D.any()
    entries = _orbslam3(load_rig(CALIB / "wide6_1280x720.yaml"), "KannalaBrandt8")
    del entries["Camera2.k4"]  # Kannala-Brandt has no default: all four are the model
    with pytest.raises(CalibrationError, match=r"settings.yaml.*'Camera2.k4': missing"):
        load_rig(_write(tmp_path, entries))


def test_orbslam3_rectified_pair_has_no_distortion_and_the_baseline_along_x(tmp_path, paper_rig):
    entries = {"Camera.type": '"Rectified"', "Camera.width": 640, "Camera.height": 480, "Stereo.b": 0.0745}
    entries |= _intrinsics("Camera1", paper_rig.left, ("k1", "k2"))  # ignored: the images are rectified
    rig = load_rig(_write(tmp_path, entries))
    assert not rig.left.D.any() and rig.left == rig.right and rig.left.model == "radtan"
    np.testing.assert_array_equal(rig.R, np.eye(3))
    np.testing.assert_array_equal(rig.T, [-0.0745, 0.0, 0.0])
    np.testing.assert_array_equal(rig.left.K, [[paper_rig.left.K[0, 0], 0, paper_rig.left.K[0, 2]],
                                               [0, paper_rig.left.K[1, 1], paper_rig.left.K[1, 2]], [0, 0, 1]])  # fmt: skip


def test_orbslam2_with_raw_cameras_recovers_the_rig_they_were_rectified_from(tmp_path, strong_rig):
    back = load_rig(_write(tmp_path, _orbslam2_raw(strong_rig)))
    for got, want in ((back.left, strong_rig.left), (back.right, strong_rig.right)):
        np.testing.assert_allclose(got.K, want.K, atol=1e-12)
        np.testing.assert_allclose(got.D, want.D, atol=1e-12)
    np.testing.assert_allclose(back.R, strong_rig.R, atol=1e-9)
    np.testing.assert_allclose(back.T, strong_rig.T, atol=1e-9)
    # a plain list of nine numbers is a 3x3 K as well
    entries = _orbslam2_raw(strong_rig) | {"LEFT.K": strong_rig.left.K.ravel()}
    np.testing.assert_array_equal(load_rig(_write(tmp_path, entries)).left.K, strong_rig.left.K)


def test_orbslam2_rectified_pair_takes_the_baseline_from_bf(tmp_path, paper_rig):
    cam = paper_rig.left
    entries = _intrinsics("Camera", cam) | {"Camera.bf": 0.0745 * cam.K[0, 0], "Camera.width": 640,
                                            "Camera.height": 480}  # fmt: skip
    rig = load_rig(_write(tmp_path, entries))
    np.testing.assert_allclose(rig.T, [-0.0745, 0, 0], atol=1e-15)
    assert not rig.left.D.any() and rig.left.K[0, 0] == cam.K[0, 0]


def test_orbslam_image_size_from_camera_then_left_then_the_caller(tmp_path, k3_rig):
    entries = _orbslam3(k3_rig)
    del entries["Camera.width"], entries["Camera.height"]
    with pytest.raises(CalibrationError, match=r"settings.yaml.*'Camera.width'.*image_size"):
        load_rig(_write(tmp_path, entries))
    assert load_rig(_write(tmp_path, entries), image_size=(1600, 1200)).size == (1600, 1200)
    entries |= {"LEFT.width": 1600, "LEFT.height": 1200}
    assert load_rig(_write(tmp_path, entries), image_size=(800, 600)).size == (1600, 1200)
    entries |= {"Camera.width": 1600}  # a width without its height is no size: LEFT's is used
    del entries["LEFT.height"]
    with pytest.raises(CalibrationError, match="image size missing"):
        load_rig(_write(tmp_path, entries))
    raw = _orbslam2_raw(k3_rig)
    for key in ("Camera.width", "Camera.height", "RIGHT.width", "RIGHT.height"):
        del raw[key]
    assert load_rig(_write(tmp_path, raw)).size == (1600, 1200)  # LEFT's size, for both cameras
    for key in ("LEFT.width", "LEFT.height"):
        del raw[key]
    assert load_rig(_write(tmp_path, raw), image_size=(1600, 1200)).right.size == (1600, 1200)


@pytest.mark.parametrize(("layout", "edit", "field"), [
    ("orbslam3", {"Camera1.fx": -1.0}, "Camera1.fx"),
    ("orbslam3", {"Camera2.fy": 0.0}, "Camera2.fx"),
    ("orbslam3", {"Camera.width": 0}, "Camera.width"),
    ("orbslam3", {"Stereo.T_c1_c2": np.diag([1.0, 1.0, 2.0, 1.0])}, "Stereo.T_c1_c2"),
    ("orbslam3", {"Stereo.T_c1_c2": np.eye(4)}, "Stereo.T_c1_c2"),
    ("orbslam3", {"Stereo.T_c1_c2": np.vstack([np.eye(4)[:3], [0, 0, 1, 1]])}, "Stereo.T_c1_c2"),
    ("orbslam3", {"Stereo.T_c1_c2": np.eye(3)}, "Stereo.T_c1_c2"),
    ("rectified", {"Stereo.b": 0.0}, "Stereo.b"),
    ("orbslam2", {"Camera.bf": 0.0}, "Camera.bf"),
    ("orbslam2", {"Camera.fx": "fx"}, "Camera.fx"),
    ("raw", {"LEFT.K": np.array([[-900.0, 0, 800], [0, 900, 600], [0, 0, 1]])}, "LEFT.K"),
    ("raw", {"RIGHT.K": np.eye(3)[:2]}, "RIGHT.K"),
    ("raw", {"RIGHT.D": np.zeros(3)}, "RIGHT.D"),
    ("raw", {"RIGHT.width": 0}, "RIGHT.width"),
    ("raw", {"RIGHT.R": np.diag([1.0, 1.0, -1.0])}, "RIGHT.R"),
    ("raw", {"RIGHT.P": np.hstack([np.eye(3), np.zeros((3, 1))])}, "RIGHT.P"),
    ("raw", {"LEFT.R": "[1, 0]"}, "LEFT.R"),
    ("raw", {"LEFT.R": "!!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: i\n   data: [1, 0, 0, 0, 1, 0, 0, 0, 1]"},
     "LEFT.R"),
])  # fmt: skip
def test_a_bad_orbslam_value_is_refused_naming_the_file_and_its_field(tmp_path, k3_rig, paper_rig, layout, edit,
                                                                      field):  # fmt: skip
    entries = {
        "orbslam3": lambda: _orbslam3(k3_rig),
        "rectified": lambda: {"Camera.type": '"Rectified"', "Camera.width": 640, "Camera.height": 480,
                              "Stereo.b": 0.07} | _intrinsics("Camera1", paper_rig.left),  # fmt: skip
        "orbslam2": lambda: _intrinsics("Camera", paper_rig.left) | {"Camera.bf": 30.0, "Camera.width": 640,
                                                                     "Camera.height": 480},  # fmt: skip
        "raw": lambda: _orbslam2_raw(k3_rig),
    }[layout]() | edit
    path = _write(tmp_path, entries, "orb_settings.yaml")
    with pytest.raises(CalibrationError) as err:
        load_rig(path)
    assert err.value.source == str(path) and err.value.field == field, str(err.value)
