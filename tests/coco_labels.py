"""COCO keypoint label files for the label reader's and the detector scores' tests: one image,
people whose shoulders can be moved to make swaps."""

from __future__ import annotations

import json
from pathlib import Path

NAMES = ["nose", "left_eye", "right_eye", "left_shoulder", "right_shoulder", "left_hip", "right_hip"]


def coco_file(tmp_path: Path, annotations, names=NAMES) -> Path:
    doc = {"images": [{"id": 1, "file_name": "a.jpg"}], "categories": [{"id": 1, "keypoints": names}],
           "annotations": annotations}  # fmt: skip
    path = tmp_path / "labels.json"
    path.write_text(json.dumps(doc))
    return path


def coco_person(lsx=120.0, rsx=80.0, v=2, box=(50, 50, 100, 200)):
    kp = [100, 60, v, 110, 58, v, 90, 58, v, lsx, 100, v, rsx, 100, v, 115, 200, v, 85, 200, v]
    return {"id": 7, "image_id": 1, "category_id": 1, "keypoints": kp, "bbox": list(box)}
