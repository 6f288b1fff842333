"""The f2f_track log format: write-then-read round trips and malformed logs.

Assumptions: logs are JSON Lines, header first; pixels are written to 1e-4 px and ground truth
to 1e-9 m (f2f_track.io.log); frames in KEYPOINTS order with null for a missing keypoint.
"""

import dataclasses
import json
import os

import numpy as np
import pytest

from f2f_track.errors import CalibrationError, LogFormatError
from f2f_track.io.log import Log, LogWriter, read_log, rig_from_dict, rig_to_dict, write_log
from f2f_track.keypoints import KEYPOINTS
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


def _estimate(rng, t_s: float, ambiguous: bool):
    """An estimate of random values in every field (a covariance that is no diagonal, flags)."""
    from f2f_track.estimate import Estimate
    from f2f_track.geometry.se3 import exp_twist

    A = rng.normal(size=(6, 6))
    return Estimate(t_s=t_s, status="tracking" if not ambiguous else "coasting",
                    body2cam=exp_twist(rng.normal(size=6)), shape_body=rng.normal(size=(6, 3)),
                    setpoint_px=rng.uniform(0, 640, (6, 2)), setpoint_norm=rng.normal(size=(6, 2)),
                    setpoint_depth_m=rng.uniform(1, 3, 6), features_px=rng.uniform(0, 640, (6, 2)),
                    depth_m=rng.uniform(1, 3, 6), covariance=A @ A.T, flags=("swap:left:shoulders",) * ambiguous,
                    orientation_ambiguous=ambiguous)  # fmt: skip


def test_logged_estimates_and_commands_read_back_as_written(tmp_path, scenario, rng):
    """Every field of an estimate and of its IBVS step, a frame without an estimate (null), one
    without a command, and one that is orientation-ambiguous with a flag."""
    from f2f_track.ibvs.law import IBVSCommand

    log = scenario.to_log({})
    n = len(log)
    ests = [None if j == 1 else _estimate(rng, float(log.t_s[j]), ambiguous=j % 2 == 0) for j in range(n)]
    cmds = [None if j in (1, 2) else IBVSCommand(rng.normal(size=6), rng.normal(size=12), None) for j in range(n)]
    path = tmp_path / "tracked.jsonl"
    write_log(path, dataclasses.replace(log, estimates=tuple(ests), commands=tuple(cmds)))
    back = read_log(path)
    assert back.estimates[1] is None and back.commands[1] is None and back.commands[2] is None
    for j in (0, 2, 3):
        got, want = back.estimates[j], ests[j]
        assert (got.status, got.flags, got.orientation_ambiguous, got.t_s) == (
            want.status, want.flags, want.orientation_ambiguous, want.t_s)
        assert got.orientation_ambiguous is (j % 2 == 0)
        for k in ("body2cam", "shape_body", "setpoint_px", "setpoint_norm", "setpoint_depth_m", "features_px",
                  "depth_m"):  # fmt: skip
            np.testing.assert_allclose(getattr(got, k), getattr(want, k), rtol=0, atol=5.001e-10, err_msg=k)
        np.testing.assert_array_equal(got.covariance, want.covariance)  # written exactly
    for j in (0, 3):
        np.testing.assert_allclose(back.commands[j].twist, cmds[j].twist, rtol=0, atol=5.001e-10)
        np.testing.assert_allclose(back.commands[j].error, cmds[j].error, rtol=0, atol=5.001e-10)
    # read back, written again: the same file
    again = tmp_path / "again.jsonl"
    write_log(again, back)
    assert again.read_text() == path.read_text()


def test_a_logged_estimate_without_covariance_flags_or_ibvs_reads_with_their_defaults(log_path):
    lines = _lines(log_path)
    bare = {k: v for k, v in _est_record().items() if k not in ("flags", "orientation_ambiguous")}
    bare |= {"ibvs": None}
    for n in range(2, len(lines) + 1):
        _edit(log_path, n, lambda s: json.dumps({**json.loads(s), "estimate": bare}))
    log = read_log(log_path)
    est = log.estimates[0]
    assert est.covariance is None and est.flags == () and est.orientation_ambiguous is False
    assert log.commands == (None,) * len(log)


def test_an_estimate_that_is_not_finite_is_not_written(tmp_path, rng):
    est = _estimate(rng, 0.0, ambiguous=False)
    bad = dataclasses.replace(est, depth_m=np.array([2.0, np.nan, 2, 2, 2, 2]))
    with pytest.raises(LogFormatError, match="not finite"), LogWriter(tmp_path / "x.jsonl") as w:
        w.write(0.0, np.zeros((6, 3)), np.zeros((6, 3)), estimate=bad)
    assert not (tmp_path / "x.jsonl").exists()


def test_crlf_line_ends_blank_lines_and_likelihoods_of_exactly_0_and_1_read(log_path):
    plain = read_log(log_path)
    lines = _lines(log_path)
    rec = json.loads(lines[1])
    rec["left"][0][2], rec["right"][1][2] = 0.0, 1.0
    lines[1] = json.dumps(rec)
    lines.insert(3, "")  # a blank line between frames is skipped, not the end of the log
    log_path.write_bytes(("\r\n".join(lines) + "\r\n").encode())
    log = read_log(log_path)
    assert len(log) == len(plain) and log.left[0, 0, 2] == 0.0 and log.right[0, 1, 2] == 1.0
    np.testing.assert_array_equal(log.t_s, plain.t_s)
    assert log.source == str(log_path)


def test_a_repeated_timestamp_is_refused_even_with_the_frame_counter_right(log_path):
    _edit(log_path, 3, lambda s: json.dumps({**json.loads(s), "t_s": json.loads(_lines(log_path)[1])["t_s"]}))
    with pytest.raises(LogFormatError, match=r"dive.jsonl:3 \(frame 1\): timestamp .* does not increase"):
        read_log(log_path)


def test_a_log_of_only_its_header_has_no_frames(tmp_path, paper_rig):
    path = tmp_path / "empty.jsonl"
    with LogWriter(path, paper_rig):
        pass
    log = read_log(path)
    assert len(log) == 0 and log.left.shape == log.right.shape == (0, 6, 3) and log.rig == paper_rig
    assert log.images is None and log.body2cam is None and log.estimates is None


def test_the_message_names_the_truth_field_and_what_is_in_some_frames_only(log_path):
    _edit(log_path, 4, lambda s: json.dumps({**json.loads(s), "truth": {**json.loads(s)["truth"],
                                                                         "shape_body": [[0.0] * 3] * 5}}))  # fmt: skip
    with pytest.raises(LogFormatError, match=r"dive.jsonl:4 \(frame 2\): truth.shape_body: expected shape"):
        read_log(log_path)
    _edit(log_path, 4, lambda s: json.dumps({k: v for k, v in json.loads(s).items() if k != "truth"}
                                            | {"images": {"left": "a.png", "right": "b.png"}}))  # fmt: skip
    with pytest.raises(LogFormatError, match=r"images in 1 of \d+ frames"):
        read_log(log_path)


def test_a_null_row_is_a_missing_detection_only_in_detections(log_path):
    _edit(log_path, 2, lambda s: json.dumps({**json.loads(s), "truth": {**json.loads(s)["truth"],
                                                                         "body2cam": [None] + np.eye(4)[1:].tolist()}}))  # fmt: skip
    with pytest.raises(LogFormatError, match="truth.body2cam: expected numbers"):
        read_log(log_path)


def test_a_rig_without_a_model_is_radial_tangential_and_errors_name_the_log(paper_rig, fisheye_rig, tmp_path):
    d = rig_to_dict(paper_rig)
    for cam in ("left", "right"):
        del d[cam]["model"]
    assert rig_from_dict(d) == paper_rig
    header = {"format": "f2f_track-log", "version": 1, "keypoints": list(KEYPOINTS), "rig": rig_to_dict(fisheye_rig)}
    header["rig"]["T"] = [0.0, 0.0, 0.0]
    path = tmp_path / "rigged.jsonl"
    path.write_text(json.dumps(header) + "\n")
    with pytest.raises(CalibrationError) as err:
        read_log(path)
    assert err.value.source == str(path) and err.value.field == "rig.T"


SITE = "Plongée à Anse-Bertrand, 10 m"


def test_a_utf8_log_reads_whatever_the_locale(tmp_path):
    """A log is UTF-8 whatever the machine's locale: one edited by hand with non-ASCII text
    (our writer escapes it) reads on a C-locale robot computer too."""
    import subprocess
    import sys

    path = tmp_path / "l.jsonl"
    with LogWriter(path, meta={"site": SITE}) as w:
        w.write(0.0, np.zeros((6, 3)), np.zeros((6, 3)))
    lines = _lines(path)
    lines[0] = json.dumps(json.loads(lines[0]), ensure_ascii=False)
    path.write_bytes(("\n".join(lines) + "\n").encode("utf-8"))
    assert "Plongée".encode() in path.read_bytes()
    code = ("import sys\nfrom f2f_track.io.log import read_log\n"
            f"print(read_log(sys.argv[1]).meta['site'] == {SITE!r})").encode("ascii", "backslashreplace").decode()
    env = {k: v for k, v in os.environ.items() if not k.startswith(("LC_", "LANG", "PYTHONUTF8"))}
    env |= {"LC_ALL": "C", "PYTHONCOERCECLOCALE": "0", "PYTHONUTF8": "0"}
    out = subprocess.run([sys.executable, "-c", code, str(path)], env=env, capture_output=True, text=True)
    assert out.stdout.strip() == "True", out.stderr[-400:]


def test_the_true_setpoint_takes_its_anchor(log_path, paper_rig, scenario):
    log = read_log(log_path)
    centroid = log.true_setpoint_px(paper_rig, 2.0)
    nose = log.true_setpoint_px(paper_rig, 2.0, "nose_bridge")
    assert np.abs(nose - centroid).max() > 5.0
    np.testing.assert_allclose(nose, scenario.true_setpoint_px(2.0, "nose_bridge"), atol=1e-6)
