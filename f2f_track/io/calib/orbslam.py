"""ORB-SLAM2 and ORB-SLAM3 stereo settings files (OpenCV FileStorage YAML), read only.

- **ORB-SLAM3**, ``Camera.type: "PinHole"`` or ``"KannalaBrandt8"``: ``Camera1.fx, fy, cx, cy``
  and ``Camera1.k1, k2, p1, p2[, k3]`` (pinhole, radial-tangential) or ``Camera1.k1 .. k4``
  (Kannala-Brandt: equidistant), the same for ``Camera2``, and ``Stereo.T_c1_c2`` (4x4): the
  second camera's pose in the first's frame, ``p_c1 = T_c1_c2 p_c2``; our ``camL2camR`` is its
  inverse. ``Camera.type: "Rectified"``: ``Camera1.*`` of the rectified pair (no distortion)
  and the baseline ``Stereo.b`` (m): ``R = I``, ``T = (-b, 0, 0)``.
- **ORB-SLAM2**: ``Camera.fx, fy, cx, cy`` of the rectified images and ``Camera.bf`` (the
  baseline times fx, px m). With ``LEFT.K, D, R, P`` and ``RIGHT.*`` (the raw cameras and
  their rectification, as EuRoC's file) the raw cameras are used, the extrinsics recovered as
  from a ROS camera_info pair (:func:`f2f_track.io.calib.ros.extrinsics_from_rectification`:
  ``b = -RIGHT.P[0, 3] / RIGHT.P[0, 0]``, ``R = RIGHT.R^T LEFT.R``, ``T = -RIGHT.R^T (b, 0,
  0)``); without them the
  rectified pinhole pair (``Camera.k*`` must then be zero: ORB-SLAM2 takes stereo images as
  rectified).

Image size: ``Camera.width``/``Camera.height`` (ORB-SLAM3 ``Camera.width`` too), else
``LEFT.width``/``LEFT.height``, else the caller's ``image_size``.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from f2f_track.errors import CalibrationError
from f2f_track.geometry.camera import Camera
from f2f_track.geometry.rig import StereoRig
from f2f_track.io.calib.common import field_context
from f2f_track.io.calib.opencv import _read_matrix, _Storage
from f2f_track.io.calib.ros import extrinsics_from_rectification

__all__ = ["load", "looks_like_orbslam"]

_KEY = re.compile(r"^\s*(Camera1?\.fx|Camera\.bf|Stereo\.T_c1_c2)\s*:", re.MULTILINE)


def looks_like_orbslam(text: str) -> bool:
    return bool(_KEY.search(text))


class _Settings:
    def __init__(self, path: Path):
        self.st = _Storage([path])
        self.source = str(path)

    def has(self, name: str) -> bool:
        return self.st.node((name,))[1] is not None

    def real(self, name: str, default=None) -> float:
        _, node = self.st.node((name,))
        if node is None:
            if default is not None:
                return default
            raise CalibrationError("missing", source=self.source, field=name)
        if not (node.isReal() or node.isInt()):
            raise CalibrationError(f"expected a number, got {node.string()!r}", source=self.source, field=name)
        value = node.real()
        if not np.isfinite(value):
            raise CalibrationError("not finite", source=self.source, field=name)
        return float(value)

    def string(self, name: str) -> str | None:
        _, node = self.st.node((name,))
        return None if node is None else node.string()

    def matrix(self, name: str, shape) -> np.ndarray:
        _, node = self.st.node((name,))
        if node is None:
            raise CalibrationError("missing", source=self.source, field=name)
        value = _read_matrix(node, self.source, name)
        if value is None:
            raise CalibrationError("expected an !!opencv-matrix or a list of numbers", source=self.source, field=name)
        a = np.asarray(value, dtype=np.float64)
        if shape == (-1,):
            return a.ravel()
        if a.size != int(np.prod(shape)):
            raise CalibrationError(f"expected {int(np.prod(shape))} numbers (shape {shape}), got {a.shape}",
                                   source=self.source, field=name)  # fmt: skip
        return a.reshape(shape)

    def size(self, image_size, prefix: str = "Camera") -> tuple[float, float]:
        for w, h in ((f"{prefix}.width", f"{prefix}.height"), ("Camera.width", "Camera.height"),
                     ("LEFT.width", "LEFT.height")):  # fmt: skip
            if self.has(w) and self.has(h):
                return self.real(w), self.real(h)
        if image_size is None:
            raise CalibrationError("image size missing: no Camera.width/Camera.height; pass image_size=(w, h)",
                                   source=self.source, field="Camera.width")  # fmt: skip
        return image_size

    def camera(self, prefix: str, size, model: str) -> Camera:
        K = [[self.real(f"{prefix}.fx"), 0.0, self.real(f"{prefix}.cx")],
             [0.0, self.real(f"{prefix}.fy"), self.real(f"{prefix}.cy")], [0.0, 0.0, 1.0]]  # fmt: skip
        if model == "equidistant":
            D = [self.real(f"{prefix}.k{i}") for i in range(1, 5)]
        elif model == "none":
            D = [0.0] * 4
        else:
            D = [self.real(f"{prefix}.k1", 0.0), self.real(f"{prefix}.k2", 0.0), self.real(f"{prefix}.p1", 0.0),
                 self.real(f"{prefix}.p2", 0.0), self.real(f"{prefix}.k3", 0.0)]  # fmt: skip
        with field_context(self.source, {"K": f"{prefix}.fx", "D": f"{prefix}.k1", "size": "Camera.width"}):
            return Camera(K, D, size, "equidistant" if model == "equidistant" else "radtan")


def load(path: Path, image_size=None) -> StereoRig:
    """Read an ORB-SLAM2/3 stereo settings file. Raises CalibrationError naming file and field."""
    s = _Settings(path)
    if s.has("Camera1.fx"):
        return _orbslam3(s, image_size)
    return _orbslam2(s, image_size)


def _orbslam3(s: _Settings, image_size) -> StereoRig:
    kind = (s.string("Camera.type") or "PinHole").strip('"')
    size = s.size(image_size)
    if kind == "Rectified":
        cam = s.camera("Camera1", size, "none")
        b = s.real("Stereo.b")
        with field_context(s.source, {"T": "Stereo.b"}):
            return StereoRig(cam, cam, np.eye(3), np.array([-b, 0.0, 0.0]))
    if kind not in ("PinHole", "KannalaBrandt8"):
        raise CalibrationError(f"camera type {kind!r}; expected PinHole, KannalaBrandt8 or Rectified",
                               source=s.source, field="Camera.type")  # fmt: skip
    model = "equidistant" if kind == "KannalaBrandt8" else "radtan"
    left, right = s.camera("Camera1", size, model), s.camera("Camera2", size, model)
    M = s.matrix("Stereo.T_c1_c2", (4, 4))
    if not np.allclose(M[3], (0, 0, 0, 1)):
        raise CalibrationError(f"last row must be (0, 0, 0, 1), got {M[3].tolist()}", source=s.source,
                               field="Stereo.T_c1_c2")  # fmt: skip
    R, t = M[:3, :3], M[:3, 3]
    with field_context(s.source, {"R": "Stereo.T_c1_c2", "T": "Stereo.T_c1_c2"}):
        return StereoRig(left, right, R.T, -R.T @ t)  # camL2camR = inv(T_c1_c2)


def _orbslam2(s: _Settings, image_size) -> StereoRig:
    if not s.has("Camera.bf"):
        raise CalibrationError("missing: an ORB-SLAM2 stereo file gives the baseline as Camera.bf (baseline x fx)",
                               source=s.source, field="Camera.bf")  # fmt: skip
    size = s.size(image_size)
    if s.has("LEFT.K"):
        P = s.matrix("RIGHT.P", (3, 4))
        R_l, R_r = s.matrix("LEFT.R", (3, 3)), s.matrix("RIGHT.R", (3, 3))
        cams = []
        for side in ("LEFT", "RIGHT"):
            K, D = s.matrix(f"{side}.K", (3, 3)), s.matrix(f"{side}.D", (-1,)).ravel()
            with field_context(s.source, {"K": f"{side}.K", "D": f"{side}.D", "size": f"{side}.width"}):
                cams.append(Camera(K, D, (s.real(f"{side}.width", size[0]), s.real(f"{side}.height", size[1]))))
        with field_context(s.source, {"R": "RIGHT.R", "T": "RIGHT.P"}):
            return StereoRig(cams[0], cams[1], *extrinsics_from_rectification(R_l, R_r, P))
    for k in ("Camera.k1", "Camera.k2", "Camera.p1", "Camera.p2"):
        if s.real(k, 0.0) != 0.0:
            raise CalibrationError("non-zero without LEFT/RIGHT rectification: ORB-SLAM2 takes these stereo images "
                                   "as rectified, so this file's images are not", source=s.source, field=k)  # fmt: skip
    cam = s.camera("Camera", size, "none")
    b = s.real("Camera.bf") / s.real("Camera.fx")
    with field_context(s.source, {"T": "Camera.bf"}):
        return StereoRig(cam, cam, np.eye(3), np.array([-b, 0.0, 0.0]))
