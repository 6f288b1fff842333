"""Write the example rigs in calib/, each in all three formats (OpenCV, ROS pair, Kalibr).

Usage: python scripts/make_example_rigs.py [calib]

The rigs are the team's own, modelled on common underwater stereo cameras (calib/README.md).
"""

from __future__ import annotations

import sys
from pathlib import Path

import cv2
import numpy as np

from f2f_track import Camera, StereoRig
from f2f_track.io import save_rig


def _rot(rvec) -> np.ndarray:
    return cv2.Rodrigues(np.asarray(rvec, dtype=np.float64))[0]


def aqua9() -> StereoRig:
    """9.1 cm, 1600x1200, strong barrel distortion, rectifying rotations of about 6 degrees."""
    size = (1600, 1200)
    left = Camera([[1160.0, 0, 790.0], [0, 1163.5, 590.0], [0, 0, 1]], [-0.28, 0.09, 0.0008, -0.0006], size)
    right = Camera([[1166.0, 0, 805.0], [0, 1169.0, 600.0], [0, 0, 1]], [-0.275, 0.085, -0.0005, 0.0007], size)
    direction = np.array([-1.0, 0.045, 0.055])
    return StereoRig(left, right, _rot([0.012, -0.03, 0.02]), 0.091 * direction / np.linalg.norm(direction))


def wide6() -> StereoRig:
    """6.3 cm, 1280x720, wide-angle (equidistant) lenses behind a dome port."""
    size = (1280, 720)
    left = Camera(
        [[620.0, 0, 641.5], [0, 620.5, 358.0], [0, 0, 1]], [0.021, -0.012, 0.0031, -0.0009], size, "equidistant"
    )
    right = Camera(
        [[622.0, 0, 636.0], [0, 622.2, 362.5], [0, 0, 1]], [0.019, -0.010, 0.0027, -0.0008], size, "equidistant"
    )
    return StereoRig(left, right, _rot([0.002, -0.004, 0.001]), [-0.0630, 0.0002, 0.0006])


RIGS = {
    "aqua9_1600x1200": aqua9,
    "paper_640x480": lambda: aqua9().scaled(0.4),
    "wide6_1280x720": wide6,
}


def main() -> None:
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "calib")
    out.mkdir(exist_ok=True)
    for name, make in RIGS.items():
        rig = make()
        save_rig(rig, out / f"{name}.yaml")
        save_rig(rig, out / f"{name}_left.ros.yaml", "ros", right_path=out / f"{name}_right.ros.yaml")
        save_rig(rig, out / f"{name}.kalibr.yaml", "kalibr")
        angle = np.degrees(np.linalg.norm(cv2.Rodrigues(rig.rectification.R1)[0]))
        print(f"{name}: baseline {rig.baseline_m * 100:.2f} cm, fx {rig.K_left[0, 0]:.1f} px, "
              f"left rectifying rotation {angle:.2f} deg")  # fmt: skip


if __name__ == "__main__":
    main()
