"""Hand-labelled keypoints of people in images, to measure a detector on: COCO keypoint JSON.

A COCO keypoint file (``images``, ``annotations``, ``categories``) gives each person a box
``[x, y, w, h]`` and ``keypoints`` ``[x, y, v, ...]`` in the order of its category's
``keypoints`` names (``v`` 0: not labelled, 1: labelled but hidden, 2: visible). Names are
compared in lower case with spaces as underscores, so COCO-17, CrowdPose-14, AI Challenger-14 and
PoseTrack's layouts all read with one map onto our six (:data:`DEFAULT_MAP`: the nose bridge is
the midpoint of the eyes, the neck that of the shoulders, as the published method's labels; a
keypoint whose parts are not all labelled is not scored). ``bodyparts`` replaces the map.

DeepLabCut's labelled data (``CollectedData_<scorer>.csv``/``.h5``) read through
:func:`f2f_track.io.deeplabcut.read_dlc_labels`.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from f2f_track.errors import LogFormatError
from f2f_track.keypoints import KEYPOINTS, N_KEYPOINTS

__all__ = ["LabelledPerson", "DEFAULT_MAP", "read_coco_keypoints", "read_dlc_labels", "read_labels", "normalise_name",
           "map_labels"]

#: Our six keypoints from the usual names: a keypoint is the mean of its parts.
DEFAULT_MAP: dict[str, tuple[str, ...]] = {
    "nose_bridge": ("left_eye", "right_eye"),
    "neck": ("left_shoulder", "right_shoulder"),
    "left_shoulder": ("left_shoulder",),
    "right_shoulder": ("right_shoulder",),
    "left_hip": ("left_hip",),
    "right_hip": ("right_hip",),
}
MAX_LABEL_FILE_BYTES = 256 * 1024 * 1024


@dataclass(frozen=True)
class LabelledPerson:
    """One labelled person: ``image`` path, ``truth_px`` (6, 2) raw pixels (NaN: not labelled),
    ``visible`` (6,) labelled as visible, ``box_px`` ``(x0, y0, x1, y1)``, ``source`` (file and
    annotation, for messages)."""

    image: Path
    truth_px: np.ndarray
    visible: np.ndarray
    box_px: tuple[float, float, float, float]
    source: str

    @property
    def torso_px(self) -> float:
        """Shoulder midpoint to hip midpoint, pixels (NaN without both pairs)."""
        t = self.truth_px
        return float(np.linalg.norm(0.5 * (t[2] + t[3]) - 0.5 * (t[4] + t[5])))


def normalise_name(name: str) -> str:
    return str(name).strip().lower().replace(" ", "_").replace("-", "_")


def map_labels(names, xyv: np.ndarray, mapping: dict[str, tuple[str, ...]] | None = None, where: str = "labels"
               ) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """Our six keypoints (6, 2) and their visibility (6,) from labelled parts ``xyv`` (P, 3)
    named ``names``; ``mapping`` ``{keypoint: (part, ...)}`` (default :data:`DEFAULT_MAP`)."""
    mapping = DEFAULT_MAP if mapping is None else mapping
    index = {normalise_name(n): i for i, n in enumerate(names)}
    out, vis = np.full((N_KEYPOINTS, 2), np.nan), np.zeros(N_KEYPOINTS, bool)
    for k, name in enumerate(KEYPOINTS):
        parts = [normalise_name(p) for p in mapping.get(name, ())]
        if not parts or any(p not in index for p in parts):
            continue
        rows = xyv[[index[p] for p in parts]]
        if (rows[:, 2] > 0).all() and np.isfinite(rows[:, :2]).all():
            out[k] = rows[:, :2].mean(axis=0)
            vis[k] = bool((rows[:, 2] >= 2).all())
    unknown = sorted(set(mapping) - set(KEYPOINTS))
    if unknown:
        raise LogFormatError(f"{where}: the bodypart map names {unknown}, not among {KEYPOINTS}")
    return out, vis


def _number(v, where: str) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        raise LogFormatError(f"{where}: expected a finite number, got {v!r}")
    return float(v)


def read_coco_keypoints(path, images_dir=None, mapping: dict[str, tuple[str, ...]] | None = None
                        ) -> list[LabelledPerson]:  # fmt: skip
    """Every person of a COCO keypoint file with at least one of our six labelled.

    ``images_dir``: where the ``file_name`` paths are relative to (default: the JSON's folder).

    Raises
    ------
    LogFormatError
        Not JSON, a missing field, a keypoint list of the wrong length, or a non-number; the
        message names the file and the annotation.
    """
    path = Path(path)
    images_dir = path.parent if images_dir is None else Path(images_dir)
    try:
        if path.stat().st_size > MAX_LABEL_FILE_BYTES:
            raise LogFormatError(f"{path}: larger than {MAX_LABEL_FILE_BYTES} bytes")
        doc = json.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise LogFormatError(f"{path}: cannot read it ({exc})") from None
    except (UnicodeDecodeError, json.JSONDecodeError, RecursionError) as exc:
        raise LogFormatError(f"{path}: not a JSON file ({exc})") from None
    if not isinstance(doc, dict) or not all(isinstance(doc.get(k), list) for k in ("images", "annotations",
                                                                                   "categories")):  # fmt: skip
        raise LogFormatError(f"{path}: a COCO keypoint file has lists 'images', 'annotations' and 'categories'")
    names = {}
    for n, c in enumerate(doc["categories"]):
        if not isinstance(c, dict) or not isinstance(c.get("keypoints"), list):
            raise LogFormatError(f"{path}: categories[{n}] has no 'keypoints' list of names")
        names[c.get("id")] = [str(k) for k in c["keypoints"]]
    files = {}
    for n, im in enumerate(doc["images"]):
        if not isinstance(im, dict) or "id" not in im or not isinstance(im.get("file_name"), str):
            raise LogFormatError(f"{path}: images[{n}] needs 'id' and 'file_name'")
        files[im["id"]] = im["file_name"]
    # a file that never says "visible" (2) uses 1 for every labelled point (PoseTrack): then all are
    uses_hidden = any(isinstance(a, dict) and isinstance(a.get("keypoints"), list) and 2 in a["keypoints"][2::3]
                      for a in doc["annotations"])  # fmt: skip
    out = []
    for n, a in enumerate(doc["annotations"]):
        where = f"{path}: annotations[{n}]"
        if not isinstance(a, dict) or not isinstance(a.get("keypoints"), list):
            raise LogFormatError(f"{where}: no 'keypoints' list")
        cat = names.get(a.get("category_id"), names.get(next(iter(names), None)) if len(names) == 1 else None)
        if cat is None:
            raise LogFormatError(f"{where}: category_id {a.get('category_id')!r} is not among the categories")
        kp = a["keypoints"]
        if len(kp) != 3 * len(cat):
            raise LogFormatError(f"{where}: {len(kp)} keypoint values for {len(cat)} names (x, y, v each)")
        if a.get("image_id") not in files:
            raise LogFormatError(f"{where}: image_id {a.get('image_id')!r} is not among the images")
        xyv = np.array([_number(v, f"{where} keypoints[{i}]") for i, v in enumerate(kp)]).reshape(-1, 3)
        if not uses_hidden:
            xyv[:, 2] *= 2.0
        truth, vis = map_labels(cat, xyv, mapping, where)
        if np.isnan(truth).all():
            continue
        box = a.get("bbox")
        if isinstance(box, list) and len(box) == 4:
            x, y, w, h = (_number(v, f"{where} bbox") for v in box)
            box_px = (x, y, x + w, y + h)
        else:  # the labelled points' extent
            lab = xyv[xyv[:, 2] > 0, :2]
            box_px = (*lab.min(axis=0), *lab.max(axis=0))
        rel = Path(files[a["image_id"]])
        if rel.is_absolute() or ".." in rel.parts:
            raise LogFormatError(f"{where}: image path {str(rel)!r} must be relative, inside the images folder")
        out.append(LabelledPerson(images_dir / rel, truth, vis, tuple(float(v) for v in box_px),
                                  f"{path.name}#{a.get('id', n)}"))  # fmt: skip
    return out


#: Without a labelled box, a person's box is a square this many torso lengths a side about the
#: torso's centre (a standing adult is about 3.5 torso lengths tall), else the labels' extent.
BODY_BOX_TORSOS = 4.0


def _body_box(truth: np.ndarray, xyv: np.ndarray) -> tuple[float, float, float, float]:
    torso = np.linalg.norm(0.5 * (truth[2] + truth[3]) - 0.5 * (truth[4] + truth[5]))
    if np.isfinite(torso) and torso > 0:
        cx, cy = 0.25 * (truth[2] + truth[3] + truth[4] + truth[5])
        h = 0.5 * BODY_BOX_TORSOS * torso
        return (float(cx - h), float(cy - h), float(cx + h), float(cy + h))
    lab = xyv[xyv[:, 2] > 0, :2]
    return tuple(float(v) for v in (*lab.min(axis=0), *lab.max(axis=0)))


def read_dlc_labels(path, images_dir=None, mapping: dict[str, tuple[str, ...]] | None = None
                    ) -> list[LabelledPerson]:  # fmt: skip
    """Every labelled person of a DeepLabCut ``CollectedData_<scorer>.csv`` (or ``.h5``): single- or
    multi-animal (an ``individuals`` header row: one person per individual and image), indexed
    by image path in one column (``labeled-data/video/img0000.png``) or three (DeepLabCut >= 2.2
    writes the path's parts). ``images_dir``: what the paths are relative to (default: the
    project folder above ``labeled-data``, else the CSV's folder). A person's box is a square of
    :data:`BODY_BOX_TORSOS` torso lengths about the torso (the labels' extent without one).
    ``mapping`` as for :func:`read_coco_keypoints`; the default :data:`DEFAULT_MAP` takes
    bodyparts named like COCO's (``--bodyparts`` maps others).

    Raises
    ------
    LogFormatError
        A header without ``scorer``/``bodyparts``/``coords``, columns that are not ``x, y``
        pairs, a row of another length, a non-number; the message names the file and line.
    """
    from f2f_track.io.deeplabcut import read_dlc_csv_individuals, read_dlc_h5_individuals

    path = Path(path)
    if images_dir is None:
        parts = path.resolve().parts
        images_dir = Path(*parts[: parts.index("labeled-data")]) if "labeled-data" in parts else path.parent
    images_dir = Path(images_dir)
    h5 = path.suffix.lower() in (".h5", ".hdf5")
    tables = read_dlc_h5_individuals(path) if h5 else read_dlc_csv_individuals(path)
    if next(iter(tables.values())).images is None:
        raise LogFormatError(f"{path}: indexed by frame, not by image path: not labelled data (CollectedData_*.csv)")
    out = []
    for row, image in enumerate(next(iter(tables.values())).images):
        rel = Path(image)
        if rel.is_absolute() or ".." in rel.parts:
            raise LogFormatError(f"{path}: row {row + 1}: image path {image!r} must be relative, inside the project")
        for who, table in tables.items():
            xyv = table.xyl[row].copy()
            xyv[:, 2] = np.where(np.isfinite(xyv[:, :2]).all(axis=1), 2.0, 0.0)  # labelled = visible
            truth, vis = map_labels(table.bodyparts, xyv, mapping, f"{path}: row {row + 1}")
            if np.isnan(truth).all():
                continue
            out.append(LabelledPerson(images_dir / rel, truth, vis, _body_box(truth, xyv),
                                      f"{path.name}:{image}{f' {who}' if who else ''}"))  # fmt: skip
    return out


def read_labels(path, images_dir=None, mapping: dict[str, tuple[str, ...]] | None = None) -> list[LabelledPerson]:
    """COCO keypoint JSON (``.json``) or DeepLabCut labelled data (``.csv``) by the extension."""
    suffix = Path(path).suffix.lower()
    if suffix == ".json":
        return read_coco_keypoints(path, images_dir, mapping)
    if suffix in (".csv", ".h5", ".hdf5"):
        return read_dlc_labels(path, images_dir, mapping)
    raise LogFormatError(f"{path}: expected COCO keypoint JSON (.json) or DeepLabCut labelled data (.csv, .h5)")
