"""The f2f_track log format: write-then-read round trips and malformed logs.

Assumptions: logs are JSON Lines, header first; pixels are written to 1e-4 px and ground truth
to 1e-9 m (f2f_track.io.log); frames in KEYPOINTS order with null for a missing keypoint.
"""

import dataclasses
import json

import numpy as np
import pytest

from f2f_track.errors import CalibrationError, LogFormatError
from f2f_track.io.log import Log, LogWriter, read_log, rig_from_dict, rig_to_dict, write_log
from f2f_track.sim.detector import DetectorModel
from f2f_track.sim.scenarios import SCENARIOS, make_scenario


@pytest.fixture(scope="module")
def scenario(paper_rig):
    return make_scenario(dataclasses.replace(SCENARIOS["side_on"], duration_s=3.0), paper_rig, DetectorModel(), seed=3)


@pytest.fixture()
def log_path(tmp_path, scenario):
    path = tmp_path / "dive.jsonl"
    log = scenario.to_log({"dive": 7})
    left = log.left.copy()
    left[2, 0] = np.nan  # a keypoint the detector did not report
    write_log(path, dataclasses.replace(log, left=left))
    return path


def _lines(path):
    return path.read_text().splitlines()


def test_round_trip_keeps_frames_truth_rig_and_meta(log_path, scenario, paper_rig):
    log = read_log(log_path)
    assert len(log) == scenario.t_s.size and log.has_truth
    np.testing.assert_array_equal(log.t_s, scenario.t_s)  # timestamps exactly
    assert np.isnan(log.left[2, 0]).all() and np.isnan(log.left).sum() == 3  # the missing row survives
    np.testing.assert_allclose(log.left[3:], scenario.left[3:], atol=5.001e-5)
    np.testing.assert_allclose(log.right, scenario.right, atol=5.001e-5)
    np.testing.assert_allclose(log.body2cam, scenario.body2cam, atol=5.001e-10)
    np.testing.assert_allclose(log.shape_body, scenario.shape_body, atol=5.001e-10)
    assert log.rig == paper_rig and log.meta == {"scenario": "custom", "dive": 7}
    np.testing.assert_allclose(log.true_setpoint_px(paper_rig, 2.0), scenario.true_setpoint_px(2.0), atol=1e-6)


def test_rig_as_dict_round_trips_every_example_rig(paper_rig, strong_rig, fisheye_rig):
    for rig in (paper_rig, strong_rig, fisheye_rig):
        assert rig_from_dict(json.loads(json.dumps(rig_to_dict(rig)))) == rig


def test_streaming_writer_with_images_and_no_truth(tmp_path):
    path = tmp_path / "robot.jsonl"
    det = np.full((6, 3), np.nan)
    det[1] = (320.5, 200.25, 0.9)
    with LogWriter(path, meta={"robot": "aqua"}) as w:
        for j in range(3):
            w.write(0.1 * j, det, det, images=(f"l/{j:04d}.png", f"r/{j:04d}.png"))
    log = read_log(path)
    assert log.rig is None and not log.has_truth and log.images[2] == ("l/0002.png", "r/0002.png")
    assert log.left[0, 1].tolist() == [320.5, 200.25, 0.9] and np.isnan(log.left[0, 0]).all()
    with pytest.raises(LogFormatError, match="no ground truth"):
        log.true_setpoint_px(None, 2.0)


def test_writer_refuses_what_the_reader_would_reject(tmp_path):
    with LogWriter(tmp_path / "w.jsonl") as w:
        w.write(1.0, np.zeros((6, 3)), np.zeros((6, 3)))
        with pytest.raises(LogFormatError, match="frame 1: timestamp 1.0 does not increase"):
            w.write(1.0, np.zeros((6, 3)), np.zeros((6, 3)))
        with pytest.raises(LogFormatError, match=r"right has shape \(5, 3\)"):
            w.write(2.0, np.zeros((6, 3)), np.zeros((5, 3)))


def _edit(path, line_no, fn):
    lines = _lines(path)
    lines[line_no - 1] = fn(lines[line_no - 1])
    path.write_text("\n".join(lines) + "\n")


def _set(field, value):
    def fn(line):
        rec = json.loads(line)
        rec[field] = value
        return json.dumps(rec)

    return fn


@pytest.mark.parametrize(
    "line_no, fn, match",
    [
        (1, lambda s: s[:20], r":1: header is not JSON"),
        (1, _set("format", "rosbag"), r":1: not an f2f_track log"),
        (1, _set("version", 9), r":1: version 9 not supported"),
        (1, _set("keypoints", ["nose"]), r":1: keypoints"),
        (1, _set("meta", [1, 2]), r":1: meta is a list, expected an object"),
        (1, lambda s: s[:-1] + ', "x": ' + "9" * 5000 + "}", r":1: header is not usable JSON \(ValueError"),
        (1, lambda s: s[:-1] + ', "x": ' + "[" * 100000 + "]" * 100000 + "}", r":1: header is not usable JSON"),
        (4, _set("t_s", 10**400), r":4 \(frame 2\): int too large to convert to float"),
        (3, _set("left", [[10**400, 2, 0.5]] * 6), r":3 \(frame 1\): left: expected numbers"),
        (3, _set("left", [[True, 2, 0.5]] * 6), r":3 \(frame 1\): left: expected numbers"),
        (5, lambda s: s[: len(s) // 2], r":5 \(frame 3\): not JSON .*truncated"),
        (5, _set("t_s", 0.0), r":5 \(frame 3\): timestamp 0.0 does not increase"),
        (4, _set("t_s", "soon"), r":4 \(frame 2\): could not convert"),
        (6, _set("frame", 7), r":6 \(frame 4\): frame counter 7, expected 4"),
        (
            3,
            lambda s: json.dumps({k: v for k, v in json.loads(s).items() if k != "right"}),
            r":3 \(frame 1\): missing or malformed field 'right'",
        ),
        (3, _set("left", [[1, 2, 0.5]] * 5), r":3 \(frame 1\): left: expected shape \(6, 3\), got \(5, 3\)"),
        (3, _set("left", [[1, "x", 0.5]] * 6), r":3 \(frame 1\): left: expected numbers"),
        (3, _set("right", [[1, 2, 1.5]] * 6), r":3 \(frame 1\): right: infinite value or likelihood outside \[0, 1\]"),
        (
            3,
            _set("truth", {"body2cam": [[1, 0, 0, 0]] * 3, "shape_body": [[0, 0, 0]] * 6}),
            r":3 \(frame 1\): truth.body2cam: expected shape \(4, 4\)",
        ),
    ],
)
def test_malformed_logs_name_the_line_and_frame(log_path, line_no, fn, match):
    _edit(log_path, line_no, fn)
    with pytest.raises(LogFormatError, match=match) as info:
        read_log(log_path)
    assert str(log_path) in str(info.value)


def test_bad_rig_in_the_header_names_the_field(log_path):
    _edit(log_path, 1, lambda s: json.dumps({**json.loads(s), "rig": {**json.loads(s)["rig"], "T": [0.09, 0, 0]}}))
    with pytest.raises(CalibrationError, match=r"field 'rig.T'.*swap them"):
        read_log(log_path)


def test_truth_in_some_frames_only_is_refused(log_path):
    _edit(log_path, 3, lambda s: json.dumps({k: v for k, v in json.loads(s).items() if k != "truth"}))
    n = len(_lines(log_path)) - 1
    with pytest.raises(LogFormatError, match=f"truth in {n - 1} of {n} frames"):
        read_log(log_path)


def test_a_line_separator_inside_a_string_does_not_split_the_line(log_path):
    lines = log_path.read_text().split("\n")
    head = json.loads(lines[0])
    head["meta"] = {"note": "diver\u2028two"}
    lines[0] = json.dumps(head, ensure_ascii=False)
    log_path.write_text("\n".join(lines), encoding="utf-8")
    log = read_log(log_path)
    assert log.meta["note"] == "diver\u2028two" and len(log) == len(lines) - 2


def test_empty_and_missing_files(tmp_path):
    (tmp_path / "empty.jsonl").write_text("")
    with pytest.raises(LogFormatError, match="empty file"):
        read_log(tmp_path / "empty.jsonl")
    with pytest.raises(LogFormatError, match="cannot read"):
        read_log(tmp_path / "missing.jsonl")


def test_log_length_and_truth_flag():
    log = Log(np.zeros(0), np.zeros((0, 6, 3)), np.zeros((0, 6, 3)))
    assert len(log) == 0 and not log.has_truth


def _est_record(**over):
    est = {"status": "tracking", "body2cam": np.eye(4).tolist(), "shape_body": np.zeros((6, 3)).tolist(),
           "setpoint_px": np.zeros((6, 2)).tolist(), "setpoint_norm": np.zeros((6, 2)).tolist(),
           "setpoint_depth_m": [2.0] * 6, "features_px": np.zeros((6, 2)).tolist(), "depth_m": [2.0] * 6,
           "covariance": None, "flags": [], "orientation_ambiguous": False,
           "ibvs": {"error": [0.0] * 12, "twist": [0.0] * 6}}  # fmt: skip
    return {**est, **over}


@pytest.mark.parametrize("estimate, match", [
    (_est_record(status="dancing"), "estimate: expected an object with a status"),
    (_est_record(depth_m=[2.0] * 5), r"estimate.depth_m: expected shape \(6,\)"),
    (_est_record(covariance=[[1.0]]), r"estimate.covariance: expected shape \(6, 6\)"),
    (_est_record(flags="swap"), "estimate.flags: expected a list of strings"),
    (_est_record(ibvs={"error": [0.0] * 12, "twist": [0.0] * 5}), r"estimate.ibvs.twist"),
])  # fmt: skip
def test_a_malformed_logged_estimate_names_the_line_and_field(log_path, estimate, match):
    lines = _lines(log_path)
    for n in range(2, len(lines) + 1):  # every frame has an estimate field, or the log is refused
        _edit(log_path, n, lambda s: json.dumps({**json.loads(s), "estimate": None}))
    _edit(log_path, 3, lambda s: json.dumps({**json.loads(s), "estimate": estimate}))
    with pytest.raises(LogFormatError, match=f"{log_path.name}:3 .*{match}"):
        read_log(log_path)


def test_a_logged_estimate_reads_back_and_a_partial_one_is_refused(log_path):
    lines = _lines(log_path)
    for n in range(2, len(lines) + 1):
        _edit(log_path, n, lambda s: json.dumps({**json.loads(s), "estimate": _est_record()}))
    log = read_log(log_path)
    assert log.estimates[0].status == "tracking" and np.allclose(log.estimates[0].depth_m, 2.0)
    assert log.commands[0].twist.shape == (6,)
    _edit(log_path, 2, lambda s: json.dumps({k: v for k, v in json.loads(s).items() if k != "estimate"}))
    with pytest.raises(LogFormatError, match=f"estimate in {len(lines) - 2} of {len(lines) - 1} frames"):
        read_log(log_path)


def _position(path, where: str) -> int:
    """The line number (1-based) of the first, a middle or the last frame line."""
    n = len(_lines(path))
    return {"first": 2, "middle": n // 2, "last": n}[where]


@pytest.mark.parametrize("where", ["first", "middle", "last"])
@pytest.mark.parametrize("damage", ["truncated", "duplicated", "reordered"])
def test_a_damaged_line_anywhere_is_refused_with_its_line_named(log_path, where, damage):
    """A crash mid-write cuts a line; a careless merge duplicates or reorders lines. Wherever it
    is, the reader names that line (a duplicate or a swap is seen at the second of the two)."""
    lines = _lines(log_path)
    j = _position(log_path, where) - 1  # index of the damaged line
    if damage == "truncated":
        lines[j] = lines[j][: len(lines[j]) // 2]
        expect = j + 1
    elif damage == "duplicated":
        lines.insert(j + 1, lines[j])
        expect = j + 2
    else:  # the line and the one before it exchanged (the last with the one before it)
        k = j if j > 1 else j + 1
        lines[k - 1], lines[k] = lines[k], lines[k - 1]
        expect = k  # the frame counter breaks at the first of the two, now out of place
    log_path.write_text("\n".join(lines) + "\n")
    with pytest.raises(LogFormatError, match=rf"dive.jsonl:{expect} \(frame \d+\): "):
        read_log(log_path)
