"""ORB-SLAM2/3 settings and DSO-style calibrations: the files underwater SLAM users have."""

from __future__ import annotations

import numpy as np
import pytest

from f2f_track.errors import CalibrationError
from f2f_track.io import load_rig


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
