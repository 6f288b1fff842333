"""How well a keypoint detector finds our six keypoints on hand-labelled real images.

Each labelled person is cropped from its image (its box, ``margin`` times larger about its
centre, inside the image) and given to the detector, as a tracker's region of interest would be.
A two-stage model (:class:`~f2f_track.detect.blazepose.BlazePoseDetector`) tries, of the people its
person detector finds in the crop, the nearest the crop's centre first, then the next, then
the crop itself as its region of interest, until the landmark model finds a person. MoveNet
(:class:`~f2f_track.detect.movenet.MoveNetDetector`) and one-network models look at the whole crop.

A keypoint is correct when it is reported (likelihood at or above ``pcutoff``) within ``0.2``
torso lengths (shoulder midpoint to hip midpoint, of the labels) of its label (PCK@0.2). A
pair (shoulders, hips) is swapped when both are reported and the crossed assignment lies closer
to the labels than the given one. A pair whose labels lie within two PCK radii of each other (a
person side-on: the two hips nearly one point) is swapped or not by a few pixels either way, and
both of its assignments can be correct; ``swap_rate_apart`` counts only the pairs whose labels
are further apart (:data:`APART_TORSO`), where a swap puts each point on the other side.

``clear`` people: their torso keypoints all labelled visible, and no other labelled person's box
covering more than 10 % of theirs.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import cv2
import numpy as np

from f2f_track.errors import ImageError
from f2f_track.keypoints import KEYPOINTS, N_KEYPOINTS

__all__ = ["PersonResult", "DetectorScore", "detect_people", "score", "LIKELIHOOD_BINS", "clear_people",
           "APART_TORSO"]  # fmt: skip

LIKELIHOOD_BINS = (0.0, 0.05, 0.2, 0.5, 0.7, 0.9, 1.0001)
PCK_FRACTION = 0.2
#: A left/right pair whose labels lie further apart than this (torso lengths; two PCK radii) can be
#: told apart at PCK's resolution.
APART_TORSO = 2 * PCK_FRACTION
OVERLAP_CROWDED = 0.1


@dataclass(frozen=True)
class PersonResult:
    """One person: the labels, the detection (6, 3) in image pixels, and the seconds it took."""

    person: object  # LabelledPerson
    detected: np.ndarray
    seconds: float
    clear: bool


def _covered(box, other) -> float:
    """Fraction of ``box`` that ``other`` covers."""
    w = min(box[2], other[2]) - max(box[0], other[0])
    h = min(box[3], other[3]) - max(box[1], other[1])
    area = max((box[2] - box[0]) * (box[3] - box[1]), 1e-9)
    return max(w, 0.0) * max(h, 0.0) / area


def clear_people(people) -> list[bool]:
    """Per person: its torso labelled visible and no other person's box covering > 10 % of it."""
    out = []
    for p in people:
        others = [q for q in people if q is not p and q.image == p.image]
        torso_visible = bool(p.visible[2:].all())
        out.append(torso_visible and all(_covered(p.box_px, q.box_px) <= OVERLAP_CROWDED for q in others))
    return out


def _crop_box(box, shape, margin: float) -> tuple[int, int, int, int]:
    h, w = shape[:2]
    cx, cy = 0.5 * (box[0] + box[2]), 0.5 * (box[1] + box[3])
    hw, hh = 0.5 * margin * (box[2] - box[0]), 0.5 * margin * (box[3] - box[1])
    x0, y0 = max(0, int(np.floor(cx - hw))), max(0, int(np.floor(cy - hh)))
    x1, y1 = min(w, int(np.ceil(cx + hw))), min(h, int(np.ceil(cy + hh)))
    return x0, y0, max(x1, x0 + 1), max(y1, y0 + 1)


def _detect_crop(detector, crop: np.ndarray) -> np.ndarray:
    from f2f_track.detect.blazepose import MAX_CANDIDATES, BlazePoseDetector

    if not isinstance(detector, BlazePoseDetector):
        return detector(crop)
    crop = detector.prepare(crop)
    h, w = crop.shape[:2]
    people = sorted(detector.find_people(crop), key=lambda p: np.hypot(p[1].cx - (w - 1) / 2, p[1].cy - (h - 1) / 2))
    rois = [r for _, r in people][: MAX_CANDIDATES - 1] + [detector.roi_from_box(0, 0, w, h, 1.25)]
    return detector.first_present(crop, rois)[0]


def detect_people(detector, people, margin: float = 1.25, transform=None, progress=None) -> list[PersonResult]:
    """Run ``detector`` on each person's crop; ``transform(image) -> image`` is applied to the
    whole image first (e.g. an underwater look). Images are read once each."""
    cache: dict = {}
    clear = clear_people(people)
    out = []
    for n, p in enumerate(people):
        if p.image not in cache:
            cache.clear()
            im = cv2.imread(str(p.image), cv2.IMREAD_COLOR)
            if im is None:
                raise ImageError(f"{p.image}: cannot read the image of {p.source}")
            cache[p.image] = im if transform is None else transform(im)
        im = cache[p.image]
        x0, y0, x1, y1 = _crop_box(p.box_px, im.shape, margin)
        crop = np.ascontiguousarray(im[y0:y1, x0:x1])
        t0 = time.perf_counter()
        kp = np.array(_detect_crop(detector, crop), dtype=np.float64)
        dt = time.perf_counter() - t0
        kp[:, 0] += x0
        kp[:, 1] += y0
        out.append(PersonResult(p, kp, dt, clear[n]))
        if progress is not None:
            progress(n + 1)
    return out


@dataclass(frozen=True)
class DetectorScore:
    """Scores over a set of people (see the module's docstring)."""

    people: int
    keypoints: int  # labelled keypoints scored
    pck: float
    pck_per_keypoint: dict
    detected_rate: float
    swap_rate: float
    swap_pairs: int
    median_error_torso: float
    median_error_per_keypoint: dict
    ms_per_crop: float
    likelihood_table: list = field(default_factory=list)  # [lo, hi, n, pck, median error / torso]
    clear_people: int = 0
    clear_pck: float = float("nan")
    swap_rate_apart: float = float("nan")  # of the pairs whose labels are more than APART_TORSO apart
    swap_pairs_apart: int = 0

    def as_dict(self) -> dict:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


def _pck(err: np.ndarray, ok: np.ndarray) -> float:
    return float(np.mean(ok & (err <= PCK_FRACTION))) if err.size else float("nan")


def score(results: list[PersonResult], pcutoff: float) -> DetectorScore:
    """PCK@0.2 torso, swaps, detected rate and the likelihood table of ``results``; people
    without both shoulders and both hips labelled (no torso length) are not scored."""
    errs, oks, liks, kidx, clear_flags = [], [], [], [], []
    swaps = pairs = swaps_apart = pairs_apart = 0
    results = [r for r in results if np.isfinite(r.person.torso_px) and r.person.torso_px > 0]
    for r in results:
        t, d = r.person.truth_px, r.detected
        torso = r.person.torso_px
        lab = np.isfinite(t).all(axis=1)
        lik = np.nan_to_num(d[:, 2], nan=0.0)
        found = np.isfinite(d[:, :2]).all(axis=1) & (lik >= pcutoff)
        e = np.where(np.isfinite(d[:, :2]).all(axis=1), np.linalg.norm(d[:, :2] - t, axis=1) / torso, np.inf)
        for k in np.flatnonzero(lab):
            errs.append(e[k])
            oks.append(found[k])
            liks.append(lik[k])
            kidx.append(k)
            clear_flags.append(r.clear)
        for a, b in ((2, 3), (4, 5)):
            if lab[a] and lab[b] and found[a] and found[b]:
                pairs += 1
                given = np.linalg.norm(d[a, :2] - t[a]) + np.linalg.norm(d[b, :2] - t[b])
                crossed = np.linalg.norm(d[a, :2] - t[b]) + np.linalg.norm(d[b, :2] - t[a])
                swaps += crossed < given
                if np.linalg.norm(t[a] - t[b]) > APART_TORSO * torso:
                    pairs_apart += 1
                    swaps_apart += crossed < given
    err, ok, lik, kidx, cl = (np.array(v) for v in (errs, oks, liks, kidx, clear_flags))
    table = []
    for lo, hi in zip(LIKELIHOOD_BINS[:-1], LIKELIHOOD_BINS[1:], strict=True):
        m = (lik >= lo) & (lik < hi) & np.isfinite(err)
        table.append([lo, min(hi, 1.0), int(m.sum()), _pck(err[m], np.ones(m.sum(), bool)),
                      float(np.median(err[m])) if m.any() else float("nan")])  # fmt: skip
    finite = np.isfinite(err) & ok
    return DetectorScore(
        people=len(results), keypoints=int(err.size), pck=_pck(err, ok),
        pck_per_keypoint={KEYPOINTS[k]: _pck(err[kidx == k], ok[kidx == k]) for k in range(N_KEYPOINTS)},
        detected_rate=float(ok.mean()) if ok.size else float("nan"),
        swap_rate=swaps / pairs if pairs else float("nan"), swap_pairs=pairs,
        swap_rate_apart=swaps_apart / pairs_apart if pairs_apart else float("nan"), swap_pairs_apart=pairs_apart,
        median_error_torso=float(np.median(err[finite])) if finite.any() else float("nan"),
        median_error_per_keypoint={KEYPOINTS[k]: float(np.median(err[finite & (kidx == k)]))
                                   if (finite & (kidx == k)).any() else float("nan") for k in range(N_KEYPOINTS)},
        ms_per_crop=float(np.median([r.seconds for r in results]) * 1e3) if results else float("nan"),
        likelihood_table=table, clear_people=int(sum(r.clear for r in results)),
        clear_pck=_pck(err[cl], ok[cl]) if cl.any() else float("nan"),
    )  # fmt: skip

