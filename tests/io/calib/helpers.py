"""What the calibration format tests share: rigs compared parameter by parameter, a file written
and read back in each format, a shipped file edited into a bad one."""

from __future__ import annotations

import numpy as np
import yaml

from f2f_track import StereoRig
from f2f_track.io import load_rig, save_rig

from ...conftest import CALIB


def same_parameters(a: StereoRig, b: StereoRig, tol=1e-9):
    for ca, cb in ((a.left, b.left), (a.right, b.right)):
        assert ca.model == cb.model and ca.size == cb.size
        np.testing.assert_allclose(ca.K, cb.K, rtol=0, atol=tol)
        np.testing.assert_allclose(ca.D, cb.D, rtol=0, atol=tol)
    np.testing.assert_allclose(a.R, b.R, rtol=0, atol=tol)
    np.testing.assert_allclose(a.T, b.T, rtol=0, atol=tol)


def points(rng):
    return np.column_stack([rng.uniform(-0.5, 0.5, (6, 2)), rng.uniform(1.0, 3.0, 6)])


def save_load(rig, fmt, tmp_path):
    if fmt == "ros":
        save_rig(rig, tmp_path / "l.yaml", "ros", right_path=tmp_path / "r.yaml")
        return load_rig(tmp_path / "l.yaml", tmp_path / "r.yaml")
    path = tmp_path / ("rig.xml" if fmt == "opencv-xml" else "rig.yaml")
    save_rig(rig, path, "opencv" if fmt.startswith("opencv") else fmt)
    return load_rig(path)


def edit_yaml(tmp_path, src, edit, name="bad.yaml"):
    doc = yaml.safe_load((CALIB / src).read_text())
    edit(doc)
    path = tmp_path / name
    path.write_text(yaml.safe_dump(doc))
    return path
