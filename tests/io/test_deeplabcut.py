"""DeepLabCut outputs into logs: CSV and H5 import with a bodypart map, and malformed files.

Assumptions: DeepLabCut's analyze_videos layout (../shared/FORMATS.md): header rows scorer /
[individuals] / bodyparts / coords, then frame index and x, y, likelihood per bodypart; pixels
are the video's raw pixels. Our own bodypart names differ from KEYPOINTS, as a lab's would.
"""

import dataclasses

import numpy as np
import pytest

from f2f_track.errors import LogFormatError
from f2f_track.io.deeplabcut import (
    import_dlc_pair,
    parse_bodypart_map,
    read_dlc,
    read_dlc_csv,
    read_timestamps,
    write_dlc_csv,
)
from f2f_track.keypoints import KEYPOINTS
from f2f_track.sim.detector import DetectorModel
from f2f_track.sim.scenarios import SCENARIOS, make_scenario

PARTS = ("head", "neck_base", "l_shoulder", "r_shoulder", "l_hip", "r_hip", "tank_valve")
MAPPING = dict(zip(PARTS[:6], KEYPOINTS, strict=True))


@pytest.fixture(scope="module")
def scenario(paper_rig):
    return make_scenario(dataclasses.replace(SCENARIOS["station_keeping"], duration_s=2.0), paper_rig,
                         DetectorModel(), seed=5)  # fmt: skip


def _xyl(det):
    """The lab's column order: our six keypoints and an extra bodypart the map ignores."""
    extra = np.tile([[100.0, 50.0, 0.99]], (det.shape[0], 1, 1))
    return np.concatenate([det, extra], axis=1)


@pytest.fixture()
def pair(tmp_path, scenario):
    left, right = tmp_path / "left_cam.csv", tmp_path / "right_cam.csv"
    L = _xyl(scenario.left)
    L[4, 2] = np.nan  # DeepLabCut leaves a cell empty: missing
    write_dlc_csv(left, PARTS, L)
    write_dlc_csv(right, PARTS, _xyl(scenario.right))
    return left, right


def test_csv_pair_imports_with_a_bodypart_map(pair, scenario):
    log = import_dlc_pair(*pair, bodyparts=MAPPING, rate_hz=15.0)
    n = scenario.t_s.size
    np.testing.assert_allclose(log.t_s, np.arange(n) / 15.0)
    want = scenario.left.copy()
    want[4, 2] = np.nan
    np.testing.assert_array_equal(log.left, want)  # repr() floats: exact
    np.testing.assert_array_equal(log.right, scenario.right)
    assert log.meta["bodyparts"] == MAPPING and not log.has_truth


def test_inline_and_file_maps_and_timestamp_file(pair, tmp_path, scenario):
    inline = ",".join(f"{k}={v}" for k, v in MAPPING.items())
    (tmp_path / "map.yaml").write_text("\n".join(f"{k}: {v}" for k, v in MAPPING.items()))
    assert parse_bodypart_map(inline) == MAPPING == parse_bodypart_map(str(tmp_path / "map.yaml"))
    stamps = tmp_path / "stamps.txt"
    t = 100.0 + np.cumsum(np.full(scenario.t_s.size, 0.07))
    stamps.write_text("# ROS time, s\n" + "\n".join(f"{x:.6f}" for x in t))
    log = import_dlc_pair(*pair, bodyparts=inline, timestamps=stamps)
    np.testing.assert_allclose(log.t_s, t, atol=1e-6)


def test_multi_animal_header_and_labelled_data(tmp_path):
    path = tmp_path / "ma.csv"
    path.write_text(
        "scorer,s,s,s,s,s,s\n"
        "individuals,diver1,diver1,diver1,diver2,diver2,diver2\n"
        "bodyparts,neck,neck,neck,neck,neck,neck\n"
        "coords,x,y,likelihood,x,y,likelihood\n"
        "0,1,2,0.5,3,4,0.6\n"
    )
    t = read_dlc_csv(path, individual="diver2")
    assert t.bodyparts == ("neck",) and t.xyl[0, 0].tolist() == [3.0, 4.0, 0.6]
    with pytest.raises(LogFormatError, match=r"multi-animal file: give the individual.*'diver1', 'diver2'"):
        read_dlc_csv(path)
    labelled = tmp_path / "CollectedData_me.csv"  # indexed by image path (one column)
    labelled.write_text("scorer,me,me,me,me\nbodyparts,neck,neck,l_hip,l_hip\ncoords,x,y,x,y\n"
                        "labeled-data/m4s1/img0000.png,1,2,,\nlabeled-data/m4s1/img0001.png,3,4,5,6\n")  # fmt: skip
    t = read_dlc_csv(labelled)
    assert t.images == ("labeled-data/m4s1/img0000.png", "labeled-data/m4s1/img0001.png")
    assert t.frames.tolist() == [0.0, 1.0] and np.isnan(t.xyl[0, 1]).all() and t.xyl[1, 1].tolist() == [5, 6, 1]
    three = tmp_path / "CollectedData_3.csv"  # DeepLabCut >= 2.2: the path in three columns, multi-animal
    three.write_text("scorer,,,me,me,me,me\nindividuals,,,d1,d1,d2,d2\nbodyparts,,,neck,neck,neck,neck\n"
                     "coords,,,x,y,x,y\nlabeled-data,m4s1,img0000.png,1,2,7,8\n")  # fmt: skip
    t = read_dlc_csv(three, individual="d2")
    assert t.images == ("labeled-data/m4s1/img0000.png",) and t.xyl[0, 0].tolist() == [7, 8, 1]
    labelled.write_text(labelled.read_text() + "labeled-data/m4s1/img0002.png,x,2,,\n")
    with pytest.raises(LogFormatError, match=r"line 6, column 2 \(neck\): 'x' is not a number"):
        read_dlc_csv(labelled)


def test_h5_reads_like_the_csv(pair, tmp_path):
    pd = pytest.importorskip("pandas")
    pytest.importorskip("tables")
    csv_table = read_dlc_csv(pair[0])
    cols = pd.MultiIndex.from_product([["DLC_resnet50_f2f"], PARTS, ["x", "y", "likelihood"]],
                                      names=["scorer", "bodyparts", "coords"])  # fmt: skip
    df = pd.DataFrame(csv_table.xyl.reshape(len(csv_table.frames), -1), columns=cols)
    h5 = tmp_path / "left_camDLC.h5"
    df.to_hdf(h5, key="df_with_missing", format="table")
    t = read_dlc(h5)
    assert t.bodyparts == PARTS
    np.testing.assert_array_equal(t.xyl, csv_table.xyl)


def _rewrite(path, fn):
    lines = path.read_text().splitlines()
    path.write_text("\n".join(fn(lines)) + "\n")


@pytest.mark.parametrize(
    "fn, match",
    [
        (lambda ls: ls[:-1] + [ls[-1][: len(ls[-1]) // 2]], r"line 32: 11 cells, expected 22 \(truncated\?\)"),
        (lambda ls: ["scorer,x"] + ls[1:], r"line 1: the scorer header row has 2 cells, the coords row 22"),
        (lambda ls: [ls[0], ls[2]] + ls[3:], r"line 2: expected the 'bodyparts' header row, got 'coords'"),
        (
            lambda ls: ls[:3] + [ls[3].replace(",", ",abc,", 1).rsplit(",", 1)[0]] + ls[4:],
            r"line 4, column 2 \(head\): 'abc' is not a number",
        ),
        (lambda ls: ls[:4] + [ls[3]] + ls[5:], r"line 5: frame index 0 does not increase"),
        (
            lambda ls: ls[:2] + [ls[2].replace("likelihood", "score")] + ls[3:],
            r"line 3: coords \['score'\], expected only x, y, likelihood",
        ),
    ],
)
def test_malformed_csv_names_the_line(pair, fn, match):
    _rewrite(pair[0], fn)
    with pytest.raises(LogFormatError, match=match) as info:
        import_dlc_pair(*pair, bodyparts=MAPPING, rate_hz=15.0)
    assert str(pair[0]) in str(info.value)


def test_missing_bodypart_and_mismatched_files(pair, tmp_path):
    with pytest.raises(LogFormatError, match=r"left_cam.csv: bodypart 'nose' is not among"):
        import_dlc_pair(*pair, bodyparts={**MAPPING, "nose": "nose_bridge"}, rate_hz=15.0)
    with pytest.raises(LogFormatError, match=r"lack \['nose_bridge'"):
        import_dlc_pair(*pair, rate_hz=15.0)
    _rewrite(pair[1], lambda ls: ls[:-1])
    with pytest.raises(LogFormatError, match="frame indices differ"):
        import_dlc_pair(*pair, bodyparts=MAPPING, rate_hz=15.0)
    with pytest.raises(LogFormatError, match="exactly one of a frame rate and a timestamp file"):
        import_dlc_pair(*pair, bodyparts=MAPPING)
    with pytest.raises(LogFormatError, match="'l_hip' is not 'bodypart=keypoint'"):
        parse_bodypart_map("head=nose_bridge,l_hip")
    with pytest.raises(LogFormatError, match="expected a DeepLabCut .csv or .h5"):
        read_dlc(tmp_path / "video.mp4")


def test_timestamp_files_are_checked(tmp_path):
    path = tmp_path / "t.txt"
    path.write_text("0.0\n0.1\n0.1\n")
    with pytest.raises(LogFormatError, match=r"t.txt: line 3: timestamp 0.1 does not increase"):
        read_timestamps(path, 3)
    path.write_text("0.0\n0.1\n")
    with pytest.raises(LogFormatError, match="2 timestamps for 3 frames"):
        read_timestamps(path, 3)
    path.write_text("0.0\nlater\n")
    with pytest.raises(LogFormatError, match="line 2: 'later' is not a number"):
        read_timestamps(path, 2)
