"""BlazePose (MediaPipe Pose, "full" landmark model) through onnxruntime: keypoints of real people.

Two networks, converted from the tflite files of the ``mediapipe==0.10.21`` wheel by
``scripts/convert_blazepose.py`` (models/README.md gives the source, licence and checksums):

1. **Person detector** (``pose_detection.onnx``, 224x224 RGB in [-1, 1], letterboxed): 2254 SSD
   anchors, each a box and four keypoints (hip centre, a point on the circle that encloses the
   body, shoulder centre, one on the upper body's circle), a score logit. Decoded as MediaPipe's
   ``TensorsToDetectionsCalculator`` (anchors of ``SsdAnchorsCalculator``, weighted NMS at IoU
   0.3, score 0.5).
2. **Landmarks** (``pose_landmark_full.onnx``, 256x256 RGB in [0, 1]) on a region of interest
   aligned with the body: centred on the hip centre, turned so that the body's axis points up,
   its side 1.25 times the enclosing circle's diameter. 39 landmarks ``(x, y, z, visibility,
   presence)`` in crop pixels (33 of the body, then the next frame's alignment points) and a
   presence score.

Our six keypoints (:data:`~f2f_track.keypoints.KEYPOINTS`): the nose bridge is the midpoint of
the eyes, the neck that of the shoulders, the person's own left and right shoulders and hips.
The likelihood of each is the person's presence score times the landmark's visibility (the
lower of the two for a midpoint). In a stream (:meth:`BlazePoseDetector.stereo`), each view's
region of interest comes from the previous frame's landmarks; the detector runs again when the
presence score falls below ``min_presence`` (the person is lost) or on the first frame, and the
landmarks are tried on its candidates in order of score until one holds a person (a detection
of part of a body, a head, gives a region of interest far too small).

onnxruntime is imported when the model is loaded, not with the package.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import cv2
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

__all__ = ["BlazePoseCard", "BlazePoseDetector", "Roi", "ssd_anchors", "decode_detections", "roi_from_points",
           "LANDMARKS"]  # fmt: skip

#: BlazePose's 33 body landmarks, in the model's order (the person's own left and right).
LANDMARKS = (
    "nose", "left_eye_inner", "left_eye", "left_eye_outer", "right_eye_inner", "right_eye", "right_eye_outer",
    "left_ear", "right_ear", "mouth_left", "mouth_right", "left_shoulder", "right_shoulder", "left_elbow",
    "right_elbow", "left_wrist", "right_wrist", "left_pinky", "right_pinky", "left_index", "right_index",
    "left_thumb", "right_thumb", "left_hip", "right_hip", "left_knee", "right_knee", "left_ankle", "right_ankle",
    "left_heel", "right_heel", "left_foot_index", "right_foot_index",
)  # fmt: skip
_EYES, _SHOULDERS = (2, 5), (11, 12)
_OURS = ((2, 5), (11, 12), (11, 11), (12, 12), (23, 23), (24, 24))  # each of our six: the mean of two landmarks
_ROI_CENTER, _ROI_SCALE = 33, 34  # the landmark model's alignment points for the next frame
DETECTOR_SIZE, LANDMARK_SIZE = 224, 256
#: Regions of interest tried per image when the landmark model finds no person in the first.
MAX_CANDIDATES = 3
N_ANCHORS = 2254


def _sigmoid(x):
    return 1.0 / (1.0 + np.exp(-np.clip(x, -100.0, 100.0)))


def ssd_anchors(size: int = DETECTOR_SIZE, strides=(8, 16, 32, 32, 32), per_layer: int = 2) -> np.ndarray:
    """Anchor centres (2254, 2), normalised to the detector's input, in the network's order:
    MediaPipe's ``SsdAnchorsCalculator`` with fixed-size anchors (layers of equal stride share
    one feature map, ``per_layer`` anchors each), offsets 0.5."""
    out = []
    n = 0
    while n < len(strides):
        same = 1
        while n + same < len(strides) and strides[n + same] == strides[n]:
            same += 1
        cells = math.ceil(size / strides[n])
        y, x = np.mgrid[0:cells, 0:cells]
        centres = np.stack([(x.ravel() + 0.5) / cells, (y.ravel() + 0.5) / cells], axis=1)
        out.append(np.repeat(centres, per_layer * same, axis=0))
        n += same
    return np.concatenate(out)


_ANCHORS = ssd_anchors()


def _iou(box: np.ndarray, boxes: np.ndarray) -> np.ndarray:
    """IoU of one (cx, cy, w, h) box with many."""
    lo = np.maximum(box[:2] - box[2:] / 2, boxes[:, :2] - boxes[:, 2:] / 2)
    hi = np.minimum(box[:2] + box[2:] / 2, boxes[:, :2] + boxes[:, 2:] / 2)
    inter = np.prod(np.clip(hi - lo, 0.0, None), axis=1)
    return inter / np.maximum(box[2] * box[3] + boxes[:, 2] * boxes[:, 3] - inter, 1e-12)


def decode_detections(raw_boxes: np.ndarray, raw_scores: np.ndarray, min_score: float = 0.5, iou: float = 0.3
                      ) -> list[tuple[float, np.ndarray, np.ndarray]]:  # fmt: skip
    """People found by the detector, most confident first: ``(score, box (4,) cx, cy, w, h,
    keypoints (4, 2))``, normalised to the detector's input; weighted non-maximum suppression."""
    raw_boxes = np.asarray(raw_boxes, dtype=np.float64).reshape(N_ANCHORS, 12)
    scores = _sigmoid(np.asarray(raw_scores, dtype=np.float64).reshape(N_ANCHORS))
    keep = np.flatnonzero(scores >= min_score)
    if keep.size == 0:
        return []
    vals = raw_boxes[keep] / DETECTOR_SIZE
    vals[:, 0::2] += _ANCHORS[keep, :1]  # x of the centre and of each keypoint
    vals[:, 1::2] += _ANCHORS[keep, 1:]
    vals[:, 2:4] -= _ANCHORS[keep]  # w, h are not offsets
    s = scores[keep]
    order = np.argsort(-s)
    vals, s = vals[order], s[order]
    out = []
    remaining = np.ones(len(s), bool)
    while remaining.any():
        top = int(np.flatnonzero(remaining)[0])
        group = remaining & (_iou(vals[top, :4], vals[:, :4]) > iou)
        w = s[group] / s[group].sum()
        merged = (vals[group] * w[:, None]).sum(axis=0)
        out.append((float(s[top]), merged[:4], merged[4:].reshape(4, 2)))
        remaining &= ~group
    return out


@dataclass(frozen=True)
class BlazePoseCard:
    """The card of the two-stage model (``kind: blazepose`` in its YAML, models/README.md):
    the two ONNX files (beside the card) and their sha256; ``pcutoff`` (the likelihood below
    which a keypoint is not used, chosen from the likelihood-versus-error table on real photos);
    ``min_detection_score`` of the person detector; ``min_presence``: below it the landmark
    model has lost the person and the detector runs again; ``white_balance_above_cast``: a
    gray-world white balance of images whose colour cast exceeds it
    (:func:`f2f_track.detect.imaging.auto_white_balance`; 0: never)."""

    detector: str
    detector_sha256: str
    landmarks: str
    landmarks_sha256: str
    pcutoff: float = 0.5
    min_detection_score: float = 0.5
    min_presence: float = 0.5
    white_balance_above_cast: float = 0.0
    name: str = "blazepose_full"
    description: str = ""
    licence: str = ""
    source: str = ""

    @classmethod
    def from_dict(cls, d: dict, source: str = "card") -> BlazePoseCard:
        fractions = ("pcutoff", "min_detection_score", "min_presence")
        return region_card(cls, d, ("detector", "landmarks"), fractions, source)


class BlazePoseDetector(RegionDetector):
    """The two BlazePose networks and, per view of a stream, the region of interest to use next
    (the calls of :class:`~f2f_track.detect.regions.RegionDetector`; a whole image goes through the
    person detector, then the landmarks)."""

    def __init__(self, detector_session, landmark_session, card: BlazePoseCard, source: str = "model"):
        self.card, self.source = card, source
        self._det, self._lmk = detector_session, landmark_session
        for sess, size, what in ((detector_session, DETECTOR_SIZE, "detector"),
                                 (landmark_session, LANDMARK_SIZE, "landmarks")):  # fmt: skip
            shape = sess.get_inputs()[0].shape
            if list(shape[1:]) != [size, size, 3]:
                raise DetectorError(f"{source}: the {what} model's input is {shape}, expected (1, {size}, {size}, 3)")
        self._det_in = detector_session.get_inputs()[0].name
        self._lmk_in = landmark_session.get_inputs()[0].name
        outs = {o.name: o.shape for o in landmark_session.get_outputs()}
        self._lmk_out = [n for n, s in outs.items() if s[-1] == 195] + [n for n, s in outs.items() if s[-1] == 1 and
                                                                       len(s) == 2]  # fmt: skip
        det_outs = {o.name: o.shape for o in detector_session.get_outputs()}
        self._det_out = [n for n, s in det_outs.items() if s[-1] == 12] + [n for n, s in det_outs.items() if s[-1] == 1]
        if len(self._lmk_out) != 2 or len(self._det_out) != 2:
            raise DetectorError(f"{source}: the models' outputs {sorted(outs)} / {sorted(det_outs)} are not "
                                "BlazePose's (landmarks (1, 195) and presence (1, 1); boxes (1, 2254, 12) and "
                                "scores (1, 2254, 1))")  # fmt: skip
        self._rois: dict[int, Roi | None] = {}
        self.stats = {"detections": 0, "tracked": 0, "lost": 0}

    @classmethod
    def from_card(cls, card: BlazePoseCard, folder: Path, source: str,
                  providers: Sequence[str] = ("CPUExecutionProvider",),
                  threads: int = 2) -> BlazePoseDetector:  # fmt: skip
        """The detector of ``card`` on sessions of ``threads`` threads (its stereo views on half
        as many each, side by side: :class:`~f2f_track.detect.regions.RegionDetector`)."""
        def opened(n: int) -> BlazePoseDetector:
            return cls(*(checked_session(folder / name, digest, source, providers, n)
                         for name, digest in ((card.detector, card.detector_sha256),
                                              (card.landmarks, card.landmarks_sha256))), card, source)  # fmt: skip

        det = opened(threads)
        if threads >= 2:
            det.side_by_side(opened(threads // 2))
        return det

    # ---- the two stages --------------------------------------------------------------------

    def find_people(self, image: np.ndarray) -> list[tuple[float, Roi]]:
        """Every person the detector finds, most confident first, with the region of interest
        of each (image pixels)."""
        h, w = image.shape[:2]
        s = DETECTOR_SIZE / max(w, h)
        rw, rh = max(1, round(w * s)), max(1, round(h * s))
        px, py = (DETECTOR_SIZE - rw) // 2, (DETECTOR_SIZE - rh) // 2
        canvas = np.zeros((DETECTOR_SIZE, DETECTOR_SIZE, 3), np.uint8)
        canvas[py : py + rh, px : px + rw] = cv2.resize(image, (rw, rh), interpolation=cv2.INTER_AREA)
        x = canvas[None, :, :, ::-1].astype(np.float32) / 127.5 - 1.0
        boxes, scores = self._det.run(self._det_out, {self._det_in: x})
        self.stats["detections"] += 1
        out = []
        for score, _, kps in decode_detections(boxes, scores, self.card.min_detection_score):
            pts = (kps * DETECTOR_SIZE - (px, py)) / (rw / w, rh / h) - 0.5  # image pixels, centres at integers
            out.append((score, roi_from_points(pts[0], pts[1])))
        return out

    def landmarks(self, image: np.ndarray, roi: Roi) -> tuple[np.ndarray, float, Roi]:
        """The 39 landmarks (39, 5) ``(u_px, v_px, z, visibility, presence)`` in image pixels,
        the presence score, and the region of interest for the next frame."""
        crop, M = warp_crop(image, roi, LANDMARK_SIZE)
        x = crop[None, :, :, ::-1].astype(np.float32) / 255.0
        raw, presence = self._lmk.run(self._lmk_out, {self._lmk_in: x})
        lm = np.asarray(raw, dtype=np.float64).reshape(39, 5).copy()
        uv = lm[:, :2] - 0.5  # crop pixels, centres at integers
        lm[:, :2] = uv @ M[:, :2].T + M[:, 2]
        lm[:, 3:] = _sigmoid(lm[:, 3:])
        p = float(np.asarray(presence).ravel()[0])
        p = p if 0.0 <= p <= 1.0 else float(_sigmoid(p))
        return lm, p, roi_from_points(lm[_ROI_CENTER, :2], lm[_ROI_SCALE, :2])

    def keypoints(self, landmarks: np.ndarray, presence: float) -> np.ndarray:
        """Our six keypoints (6, 3) ``(u_px, v_px, likelihood)`` from the 39 landmarks."""
        return pair_means(landmarks, presence * landmarks[:, 3], _OURS)

    # ---- the detector's interface ----------------------------------------------------------

    def first_present(self, image: np.ndarray, rois) -> tuple[np.ndarray, Roi | None]:
        """Landmarks on each region of interest in turn (at most :data:`MAX_CANDIDATES`) until
        the person is present (``min_presence``); our six keypoints and the next frame's region
        of interest, or NaN and None when none of them holds a person."""
        for roi in list(rois)[:MAX_CANDIDATES]:
            lm, presence, nxt = self.landmarks(image, roi)
            if presence >= self.card.min_presence:
                return self.keypoints(lm, presence), nxt
        return np.full((N_KEYPOINTS, 3), np.nan), None

    def _one(self, image: np.ndarray, roi: Roi | None) -> tuple[np.ndarray, Roi | None]:
        if roi is not None:
            kp, nxt = self.first_present(image, [roi])
            if nxt is not None:
                self.stats["tracked"] += 1
                return kp, nxt
            self.stats["lost"] += 1
        return self.first_present(image, [r for _, r in self.find_people(image)])
