"""ORB-SLAM2/3 settings and DSO-style calibrations: the files underwater SLAM users have."""

from __future__ import annotations

import numpy as np
import pytest

from f2f_track.io import load_rig


def test_dso_relative_intrinsics_match_the_same_rigs_kalibr_like_files(shared_calib):
    rig = load_rig(shared_calib / "dss_tara" / "camera0.txt")
    assert rig.left.K[0, 0] == pytest.approx(722.6491712, abs=1e-3) and rig.left.K[0, 2] == pytest.approx(344.7175, abs=1e-3)
    assert rig.right.K[1, 2] == pytest.approx(219.36, abs=1e-2) and rig.T[0] == pytest.approx(-0.06143, abs=1e-4)
    aqua = load_rig(shared_calib / "sos_slam_aqua")
    assert aqua.size == (800, 600) and np.allclose(aqua.T, [-0.0916, 0, 0]) and not aqua.left.D.any()
