"""COCO keypoint labels and the detector scores computed from them."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from f2f_track.errors import LogFormatError
from f2f_track.io.labels import read_coco_keypoints
from tests.coco_labels import coco_file, coco_person


def test_a_coco_person_maps_onto_our_six(tmp_path):
    (p,) = read_coco_keypoints(coco_file(tmp_path, [coco_person()]))
    assert np.allclose(p.truth_px[0], [100, 58])  # eye midpoint, not the nose
    assert np.allclose(p.truth_px[1], [100, 100])  # shoulder midpoint
    assert np.allclose(p.truth_px[2:], [[120, 100], [80, 100], [115, 200], [85, 200]])
    assert p.torso_px == pytest.approx(100.0) and p.box_px == (50, 50, 150, 250) and p.visible.all()
    assert p.image == tmp_path / "a.jpg"


def test_names_of_other_layouts_read_with_the_same_map(tmp_path):
    aic = ["Right Shoulder", "Left Shoulder", "Right Hip", "Left Hip", "Neck"]
    kp = [80, 100, 1, 120, 100, 1, 85, 200, 1, 115, 200, 1, 100, 95, 1]
    (p,) = read_coco_keypoints(coco_file(tmp_path, [{"image_id": 1, "category_id": 1, "keypoints": kp}], aic))
    assert np.isnan(p.truth_px[0]).all()  # no eyes: the nose bridge is not scored
    assert np.allclose(p.truth_px[2], [120, 100]) and p.visible[2]  # no 2 anywhere: 1 means labelled


def test_malformed_labels_name_the_file_and_annotation(tmp_path):
    bad = coco_person()
    bad["keypoints"] = bad["keypoints"][:-1]
    with pytest.raises(LogFormatError, match=r"labels.json: annotations\[0\]: 20 keypoint values"):
        read_coco_keypoints(coco_file(tmp_path, [bad]))
    bad = coco_person()
    bad["keypoints"][3] = "x"
    with pytest.raises(LogFormatError, match=r"annotations\[0\] keypoints\[3\]"):
        read_coco_keypoints(coco_file(tmp_path, [bad]))
    path = coco_file(tmp_path, [coco_person()])
    doc = json.loads(path.read_text())
    doc["images"][0]["file_name"] = "../../etc/passwd"
    path.write_text(json.dumps(doc))
    with pytest.raises(LogFormatError, match="must be relative"):
        read_coco_keypoints(path)
    (tmp_path / "x.json").write_text("{")
    with pytest.raises(LogFormatError, match="x.json: not a JSON file"):
        read_coco_keypoints(tmp_path / "x.json")


def _dlc_csv(path: Path, multi: bool, three_index: bool) -> Path:
    parts = ["left_eye", "right_eye", "left_shoulder", "right_shoulder", "left_hip", "right_hip"]
    who = ["diver1", "diver2"] if multi else [""]
    lead = ["", ""] if three_index else []
    cols = [(w, p, c) for w in who for p in parts for c in ("x", "y")]
    lines = [["scorer", *lead, *["me"] * len(cols)]]
    if multi:
        lines.append(["individuals", *lead, *[w for w, _, _ in cols]])
    lines += [["bodyparts", *lead, *[p for _, p, _ in cols]], ["coords", *lead, *[c for _, _, c in cols]]]
    first = [110, 58, 90, 58, 120, 100, 80, 100, 115, 200, 85, 200]
    second = [""] * 4 + [320, 100, 280, 100, 315, 200, 285, 200]  # no eyes labelled
    for img in ("img0000.png", "img0001.png"):
        index = ["labeled-data", "dive1", img] if three_index else [f"labeled-data/dive1/{img}"]
        lines.append([*index, *first, *(second if multi else [])])
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(",".join(str(c) for c in row) for row in lines) + "\n")
    return path


@pytest.mark.parametrize("suffix", [".csv", ".h5"])
@pytest.mark.parametrize("multi, three_index", [(False, False), (True, True), (True, False), (False, True)])
def test_deeplabcut_labelled_data_is_read_by_image_path(tmp_path, multi, three_index, suffix):
    from f2f_track.io.labels import read_labels

    csv = _dlc_csv(tmp_path / "proj" / "labeled-data" / "dive1" / "CollectedData_me.csv", multi, three_index)
    if suffix == ".h5":
        pytest.importorskip("tables")
        from tests.dlc_h5 import csv_to_h5

        csv = csv_to_h5(csv, csv.with_suffix(".h5"))
    people = read_labels(csv)
    assert len(people) == (4 if multi else 2)
    assert people[0].image == (tmp_path / "proj" / "labeled-data" / "dive1" / "img0000.png").resolve()
    assert np.allclose(people[0].truth_px[0], [100, 58]) and np.allclose(people[0].truth_px[1], [100, 100])
    assert people[0].box_px == (-100.0, -50.0, 300.0, 350.0)  # 4 torso lengths about the torso's centre
    if multi:
        assert np.isnan(people[1].truth_px[0]).all() and np.allclose(people[1].truth_px[2], [320, 100])
        assert people[1].source.endswith("diver2")


def test_malformed_deeplabcut_labels_name_the_line(tmp_path):
    from f2f_track.io.labels import read_labels

    csv = _dlc_csv(tmp_path / "CollectedData_me.csv", False, True)
    text = csv.read_text().splitlines()
    csv.write_text("\n".join([*text[:3], text[3].replace(",110,", ",abc,")]) + "\n")
    with pytest.raises(LogFormatError, match=r"CollectedData_me.csv: line 4, column 4 \(left_eye\): 'abc'"):
        read_labels(csv)
    csv.write_text("\n".join([*text[:3], text[3][:-4]]) + "\n")
    with pytest.raises(LogFormatError, match="line 4: 14 cells, expected 15"):
        read_labels(csv)
    pytest.importorskip("h5py")
    (tmp_path / "CollectedData_me.h5").write_bytes(b"not hdf5")
    with pytest.raises(LogFormatError, match="CollectedData_me.h5: not an HDF5 file"):
        read_labels(tmp_path / "CollectedData_me.h5")
