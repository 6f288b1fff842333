"""MoveNet SinglePose Thunder (Google, v4) through onnxruntime: keypoints of real people.

One network (``movenet_thunder.onnx``, converted from TF.js by ``scripts/convert_movenet.py``;
models/README.md gives the source, licence and checksum): a 256x256 RGB crop (integers 0-255)
in, the 17 COCO keypoints ``(y, x, score)`` out, normalised to the crop. It was trained on COCO
and Google's Active dataset, people seen from every side, so it tells a person's own left from
right when they face away, where BlazePose takes them for facing the camera.

The network finds the person nearest its crop's centre. Its pipeline (the "cropping algorithm"
of MoveNet's own tutorial, with the region turned upright as BlazePose's is):

- **an image on its own** (:meth:`MoveNetDetector.detect`): the whole image, padded to a square;
  when no torso is found upright, the image turned by a quarter, a half and three quarters (a
  diver may lie or hang upside down); when the body found is small in the image (its region
  below half the image's side) or turned more than 45 degrees from upright, once more on its
  own region, turned upright;
- **a stream** (:meth:`MoveNetDetector.stereo`): each view on the region of its previous frame's
  keypoints: centred on the hip midpoint, half its side the larger of 1.9 times the torso's
  reach and 1.2 times the body's, turned so that the shoulders lie straight above the hips;
  the whole image again when the torso is lost (its best score below ``min_torso_score``).

Our six keypoints (:data:`~f2f_track.keypoints.KEYPOINTS`): the nose bridge is the midpoint of
the eyes, the neck that of the shoulders, the person's own shoulders and hips; the likelihood is
the network's score (the lower of the two for a midpoint).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from f2f_track.detect.cards import checked_session, region_card
from f2f_track.detect.regions import (
    RegionDetector,
    Roi,
    pair_means,
    roi_from_points,
    warp_crop,
)
from f2f_track.errors import DetectorError
from f2f_track.keypoints import N_KEYPOINTS

__all__ = ["MoveNetCard", "MoveNetDetector", "COCO_KEYPOINTS", "region_of"]

#: MoveNet's 17 keypoints (COCO's order; the person's own left and right).
COCO_KEYPOINTS = (
    "nose", "left_eye", "right_eye", "left_ear", "right_ear", "left_shoulder", "right_shoulder", "left_elbow",
    "right_elbow", "left_wrist", "right_wrist", "left_hip", "right_hip", "left_knee", "right_knee", "left_ankle",
    "right_ankle",
)  # fmt: skip
_OURS = ((1, 2), (5, 6), (5, 5), (6, 6), (11, 11), (12, 12))  # each of our six: the mean of two keypoints
_SHOULDERS, _HIPS, _TORSO = (5, 6), (11, 12), (5, 6, 11, 12)
INPUT_SIZE = 256
#: The turns (radians) tried, in order, when no torso is found upright in a whole image.
TURNS = (0.0, math.pi / 2, math.pi, -math.pi / 2)
#: A body whose region is below this fraction of the image's side is looked at again, closer;
#: one whose torso is turned more than this from upright is looked at again, turned upright.
REFINE_BELOW, TILTED_ABOVE_RAD = 0.5, math.pi / 4


@dataclass(frozen=True)
class MoveNetCard:
    """The card of the MoveNet model (``kind: movenet`` in its YAML, models/README.md): its ONNX
    file (beside the card) and sha256; ``pcutoff`` (the likelihood below which a keypoint is not
    used, chosen from the likelihood-versus-error table on real photos); ``min_torso_score``:
    a region whose best shoulder or hip scores below it holds no person (the whole image is
    searched again); ``white_balance_above_cast``: a gray-world white balance of images whose
    colour cast exceeds it (:func:`f2f_track.detect.imaging.auto_white_balance`; 0: never)."""

    model: str
    model_sha256: str
    pcutoff: float = 0.2
    min_torso_score: float = 0.2
    white_balance_above_cast: float = 0.0
    name: str = "movenet_thunder"
    description: str = ""
    licence: str = ""
    source: str = ""

    @classmethod
    def from_dict(cls, d: dict, source: str = "card") -> MoveNetCard:
        return region_card(cls, d, ("model",), ("pcutoff", "min_torso_score"), source)


def region_of(keypoints: np.ndarray, min_score: float) -> Roi | None:
    """The region of interest for the next look at a body whose 17 keypoints ``(u_px, v_px,
    score)`` are given (MoveNet's cropping rule, turned upright), or None when its torso is not
    found (no shoulder or no hip at ``min_score``)."""
    ok = (keypoints[:, 2] >= min_score) & np.isfinite(keypoints).all(axis=1)  # NaN: a broken model's output
    if not (ok[list(_SHOULDERS)].any() and ok[list(_HIPS)].any()):
        return None
    uv = keypoints[:, :2]
    hips = uv[[k for k in _HIPS if ok[k]]].mean(axis=0)
    shoulders = uv[[k for k in _SHOULDERS if ok[k]]].mean(axis=0)
    torso = [k for k in _TORSO if ok[k]]
    reach_torso = np.abs(uv[torso] - hips).max()
    reach_body = np.abs(uv[ok] - hips).max()
    half = max(1.9 * reach_torso, 1.2 * reach_body, 1.0)
    axis = shoulders - hips
    n = float(np.hypot(*axis))
    up = axis / n if n > 1e-6 else np.array([0.0, -1.0])
    return roi_from_points(hips, hips + half * up, enlarge=1.0)


class MoveNetDetector(RegionDetector):
    """The MoveNet network and, per view of a stream, the region of interest to use next (the
    calls of :class:`~f2f_track.detect.regions.RegionDetector`: ``detect``, ``stereo``, ``__call__``)."""

    def __init__(self, session, card: MoveNetCard, source: str = "model"):
        self.card, self.source, self.session = card, source, session
        inp = session.get_inputs()[0]
        if list(inp.shape[1:]) != [INPUT_SIZE, INPUT_SIZE, 3] or "int32" not in inp.type:
            raise DetectorError(f"{source}: the model's input is {inp.type} {inp.shape}, expected int32 "
                                f"(1, {INPUT_SIZE}, {INPUT_SIZE}, 3)")  # fmt: skip
        out = session.get_outputs()[0]
        if list(out.shape[-2:]) != [len(COCO_KEYPOINTS), 3]:
            raise DetectorError(f"{source}: the model's output is {out.shape}, expected (1, 1, 17, 3) "
                                "(y, x, score of COCO's 17 keypoints)")  # fmt: skip
        self._in, self._out = inp.name, out.name
        self._rois: dict[int, Roi | None] = {}
        self.stats = {"searches": 0, "tracked": 0, "lost": 0}

    @classmethod
    def from_card(cls, card: MoveNetCard, folder: Path, source: str,
                  providers: Sequence[str] = ("CPUExecutionProvider",),
                  threads: int = 2) -> MoveNetDetector:  # fmt: skip
        """The detector of ``card`` on sessions of ``threads`` threads (its stereo views on half
        as many each, side by side: :class:`~f2f_track.detect.regions.RegionDetector`)."""
        def opened(n: int) -> MoveNetDetector:
            return cls(checked_session(folder / card.model, card.model_sha256, source, providers, n), card, source)

        det = opened(threads)
        if threads >= 2:
            det.side_by_side(opened(threads // 2))
        return det

    # ---- the network on one region ----------------------------------------------------------

    def keypoints17(self, image: np.ndarray, roi: Roi) -> np.ndarray:
        """COCO's 17 keypoints (17, 3) ``(u_px, v_px, score)`` in image pixels, from the crop of
        ``roi``."""
        crop, M = warp_crop(image, roi, INPUT_SIZE)
        x = np.ascontiguousarray(crop[None, :, :, ::-1], dtype=np.int32)
        yxs = np.asarray(self.session.run([self._out], {self._in: x})[0], dtype=np.float64).reshape(-1, 3)
        uv = yxs[:, [1, 0]] * INPUT_SIZE - 0.5  # crop pixels, centres at integers
        out = np.empty((len(yxs), 3))
        out[:, :2] = uv @ M[:, :2].T + M[:, 2]
        out[:, 2] = yxs[:, 2]
        return out

    @staticmethod
    def keypoints(k17: np.ndarray) -> np.ndarray:
        """Our six keypoints (6, 3) ``(u_px, v_px, likelihood)`` from COCO's 17."""
        return pair_means(k17, k17[:, 2], _OURS)

    @staticmethod
    def _torso_score(k17: np.ndarray) -> float:
        s = np.where(np.isfinite(k17).all(axis=1), k17[:, 2], 0.0)  # NaN: a broken model's output
        return float(min(s[list(_SHOULDERS)].max(), s[list(_HIPS)].max()))

    def search(self, image: np.ndarray) -> tuple[np.ndarray, Roi | None]:
        """The body in a whole image: the 17 keypoints and the region for the next look (None
        when no torso is found at any of the :data:`TURNS`). A body small in the image or
        turned from upright is looked at once more, on its own region."""
        self.stats["searches"] += 1
        h, w = image.shape[:2]
        side = float(max(w, h))
        best, best_score = None, -1.0
        for turn in TURNS:
            k17 = self.keypoints17(image, Roi((w - 1) / 2, (h - 1) / 2, side, turn))
            score = self._torso_score(k17)
            if score > best_score:
                best, best_score = k17, score
            if score >= self.card.min_torso_score:
                break
        nxt = region_of(best, self.card.min_torso_score)
        if nxt is not None and (nxt.side < REFINE_BELOW * side or abs(nxt.rotation) > TILTED_ABOVE_RAD):
            closer = self.keypoints17(image, nxt)
            if self._torso_score(closer) >= self.card.min_torso_score:
                best, nxt = closer, region_of(closer, self.card.min_torso_score)
        return best, nxt

    # ---- one image, one region (RegionDetector calls it) --------------------------------

    def _one(self, image: np.ndarray, roi: Roi | None) -> tuple[np.ndarray, Roi | None]:
        if roi is not None:
            k17 = self.keypoints17(image, roi)
            nxt = region_of(k17, self.card.min_torso_score)
            if nxt is not None:
                self.stats["tracked"] += 1
                return self.keypoints(k17), nxt
            self.stats["lost"] += 1
        k17, nxt = self.search(image)
        if nxt is None:
            return np.full((N_KEYPOINTS, 3), np.nan), None
        return self.keypoints(k17), nxt
