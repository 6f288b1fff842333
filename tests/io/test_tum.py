"""TUM trajectories: write-then-read, NaN poses left out, malformed lines.

Assumptions: TUM is 'timestamp tx ty tz qx qy qz qw' (../shared/FORMATS.md), poses body2cam.
"""

import cv2
import numpy as np
import pytest

from f2f_track.errors import LogFormatError
from f2f_track.io.tum import read_tum, write_tum


def test_round_trip(tmp_path, rng):
    T = np.tile(np.eye(4), (20, 1, 1))
    for M in T:
        M[:3, :3] = cv2.Rodrigues(rng.normal(0, 1.5, 3))[0]
        M[:3, 3] = rng.normal(0, 2, 3)
    T[7] = np.nan
    t = np.arange(20) * 0.1 + 1e9  # ROS-like epoch seconds keep their sub-millisecond part
    write_tum(tmp_path / "a.tum", t, T, comment="test")
    t2, T2 = read_tum(tmp_path / "a.tum")
    keep = np.arange(20) != 7
    np.testing.assert_allclose(t2, t[keep], atol=1e-6)
    np.testing.assert_allclose(T2, T[keep], atol=1e-8)


def test_quaternion_order_is_xyzw(tmp_path):
    M = np.eye(4)
    M[:3, :3] = cv2.Rodrigues(np.array([0.0, 0.0, np.pi / 2]))[0]  # 90 deg about z
    write_tum(tmp_path / "z.tum", [0.0], [M])
    values = [float(v) for v in (tmp_path / "z.tum").read_text().splitlines()[-1].split()]
    np.testing.assert_allclose(values[4:], [0, 0, np.sqrt(0.5), np.sqrt(0.5)], atol=1e-9)


def test_malformed(tmp_path):
    (tmp_path / "b.tum").write_text("# c\n0 1 2 3 0 0 0 1\n1 2 3\n")
    with pytest.raises(LogFormatError, match="line 3: 3 values, expected 8"):
        read_tum(tmp_path / "b.tum")
    (tmp_path / "c.tum").write_text("0 1 2 x 0 0 0 1\n")
    with pytest.raises(LogFormatError, match="line 1: non-numeric"):
        read_tum(tmp_path / "c.tum")
