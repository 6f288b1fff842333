"""The command line: demo, replay (logs and DeepLabCut pairs), simulate, table1, one-line errors.

Assumptions: logs written by `f2f-track simulate` carry their rig and ground truth; the shipped
demo logs are in examples/data/.
"""

import json

import numpy as np
import pytest

from f2f_track.app.cli import main
from f2f_track.app.demo import DEMO_LOGS
from f2f_track.io import save_rig
from f2f_track.io.deeplabcut import write_dlc_csv
from f2f_track.io.log import read_log
from f2f_track.keypoints import KEYPOINTS


def _rows(out: str, method: str):
    """Table rows of ``method``: its name, then the availability in percent."""
    return [r for r in map(str.split, out.splitlines()) if r[:1] == [method] and r[1].endswith("%")]


@pytest.fixture(scope="module")
def sim_log(tmp_path_factory):
    out = tmp_path_factory.mktemp("sim")
    assert main(["simulate", "station_keeping", "--duration-s", "4", "--sigma-px", "10", "--out", str(out)]) == 0
    return out / "station_keeping.jsonl"


def test_simulate_writes_a_log_with_truth_and_rig(sim_log, paper_rig):
    log = read_log(sim_log)
    assert log.has_truth and log.rig == paper_rig and 55 <= len(log) <= 60
    assert log.meta == {"scenario": "custom", "sigma_px": 10.0, "seed": 0, "rate_hz": 15.0}


def test_replay_prints_the_table_and_writes_outputs(sim_log, tmp_path, capsys):
    assert main(["replay", str(sim_log), "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    (tracker,), (per_frame,) = _rows(out, "tracker"), _rows(out, "per-frame")
    assert float(tracker[5]) < float(per_frame[5])  # medians (columns: method, avail, mean, +-, std, median)
    assert tracker[-1] == "0" and "against the ground truth" in out
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert set(metrics["methods"]) == {"tracker", "tracker (batch)", "kalman", "per-frame"}
    assert metrics["methods"]["tracker"]["summary"]["err_median_px"] == pytest.approx(float(tracker[5]), abs=0.06)
    for name in ("setpoints.png", "error.png", "status.png"):
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    tum = (tmp_path / "tracker.tum").read_text().splitlines()
    assert len([t for t in tum if not t.startswith("#")]) == sum(s == "tracking" or s == "coasting" or s == "initializing"
                                                                 for s in metrics["methods"]["tracker"]["status"])  # fmt: skip


def test_replay_of_a_deeplabcut_csv_pair_with_a_map(sim_log, tmp_path, capsys):
    log = read_log(sim_log)
    parts = ["eyes", "neck", "shoulder_L", "shoulder_R", "hip_L", "hip_R"]
    write_dlc_csv(tmp_path / "left.csv", parts, log.left)
    write_dlc_csv(tmp_path / "right.csv", parts, log.right)
    ref = log.true_setpoint_px(log.rig, 2.0)[-1]
    np.savetxt(tmp_path / "ref.txt", ref, header="hand-labelled setpoint u v")
    (tmp_path / "map.yaml").write_text("\n".join(f"{p}: {k}" for p, k in zip(parts, KEYPOINTS, strict=True)))
    rig = str(DEMO_LOGS[0].parent.parent.parent / "calib" / "paper_640x480.yaml")
    argv = ["replay", "--dlc", str(tmp_path / "left.csv"), str(tmp_path / "right.csv"), "--bodyparts",
            str(tmp_path / "map.yaml"), "--rate-hz", "15", "--rig", rig, "--reference", str(tmp_path / "ref.txt")]  # fmt: skip
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "against the reference setpoint" in out and len(_rows(out, "tracker")) == 1
    assert float(_rows(out, "tracker")[0][5]) < float(_rows(out, "per-frame")[0][5])
    assert main(["import-dlc", str(tmp_path / "left.csv"), str(tmp_path / "right.csv"), "--bodyparts",
                 ",".join(f"{p}={k}" for p, k in zip(parts, KEYPOINTS, strict=True)), "--rate-hz", "15",
                 "--out", str(tmp_path / "dlc.jsonl")]) == 0  # fmt: skip
    np.testing.assert_allclose(read_log(tmp_path / "dlc.jsonl").left, log.left, atol=5.001e-5)


def test_a_malformed_log_is_a_one_line_error_and_a_log_without_truth_is_reported(sim_log, tmp_path, capsys):
    lines = sim_log.read_text().splitlines()
    bad = tmp_path / "bad.jsonl"
    bad.write_text("\n".join(lines[:10] + [lines[10][:40]]) + "\n")
    assert main(["replay", str(bad)]) == 1
    err = capsys.readouterr().err.strip()
    assert err.startswith("f2f-track: error: ") and "bad.jsonl:11 (frame 9): not JSON" in err and "\n" not in err
    dlc = tmp_path / "l.csv"
    write_dlc_csv(dlc, list(KEYPOINTS), read_log(sim_log).left)
    dlc_right = tmp_path / "r.csv"
    write_dlc_csv(dlc_right, list(KEYPOINTS), read_log(sim_log).right)
    out = tmp_path / "out"
    assert main(["replay", "--dlc", str(dlc), str(dlc_right), "--rate-hz", "15", "--out", str(out), "--rig",
                 str(DEMO_LOGS[0].parent.parent.parent / "calib" / "paper_640x480.yaml")]) in (0, None)  # fmt: skip
    text = capsys.readouterr().out
    assert "no ground truth and no reference" in text and "jitter" in text
    (row,) = [line.split() for line in text.splitlines() if line.split()[:1] == ["tracker"] and "%" in line.split()[1]]
    metrics = json.loads((out / "metrics.json").read_text())
    u = metrics["methods"]["tracker"]["unlabelled"]
    assert float(row[1].rstrip("%")) == pytest.approx(100 * u["availability"], abs=0.06)
    assert u["availability"] > 0.9 and 0 < u["jitter_px_median"] < 50 and u["seconds_per_status"]["tracking"] > 1
    assert metrics["against"].startswith("nothing") and not (out / "error.png").exists()
    assert (out / "status.png").is_file() and (out / "tracker.tum").is_file()


def test_table1_prints_the_paper_layout(capsys):
    assert main(["table1", "--frames", "20"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert [c.strip() for c in out[2].split("|")[1:]] == ["1 m", "2 m", "3 m"]
    rows = [line for line in out if line.startswith(("prone", "upright", "inverted"))]
    ratios = [line.split("|")[1:] for line in out if line.split()[:1] == ["ratio"]]
    assert len(rows) == 6 and len(ratios) == 6 and all(len(r) == 3 for r in ratios)
    tracker = [line.split("|")[1:] for line in out if line.split()[:1] == ["tracker"]]
    assert all("(n=" in cell for row in tracker for cell in row)


def test_demo_replays_the_shipped_logs(tmp_path, capsys):
    assert main(["demo", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert len(_rows(out, "tracker")) == len(DEMO_LOGS) == out.count("per-frame / tracker")
    for path in DEMO_LOGS:
        assert (tmp_path / path.stem / "setpoints.png").is_file()


def test_package_error_is_one_line(capsys, tmp_path):
    assert main(["table1", "--rig", str(tmp_path / "missing.yaml")]) == 1
    err = capsys.readouterr().err.strip()
    assert err.startswith("f2f-track: error: file ") and "missing.yaml" in err and "\n" not in err


def test_unknown_command_exits_2():
    with pytest.raises(SystemExit) as info:
        main(["fly"])
    assert info.value.code == 2


def test_rig_may_be_a_ros_camera_info_pair(paper_rig, tmp_path):
    left, right = tmp_path / "left.yaml", tmp_path / "right.yaml"
    save_rig(paper_rig, left, "ros", right)
    assert main(["simulate", "station_keeping", "--duration-s", "1", "--rig", str(left), str(right),
                 "--out", str(tmp_path)]) == 0  # fmt: skip
    rig = read_log(tmp_path / "station_keeping.jsonl").rig  # R, T come back through the ROS rectification
    np.testing.assert_allclose(rig.R, paper_rig.R, atol=1e-9)
    np.testing.assert_allclose(rig.T, paper_rig.T, atol=1e-9)
    np.testing.assert_allclose(rig.left.K, paper_rig.left.K)
    with pytest.raises(SystemExit):
        main(["simulate", "station_keeping", "--rig", str(left), str(right), str(right), "--out", str(tmp_path)])


def test_simulate_a_motion_capture_take_and_replay_it_against_both_truths(tmp_path, capsys):
    from .io.test_bvh import TINY
    from .io.test_bvh import _rows as bvh_rows

    take = tmp_path / "still.bvh"
    take.write_text(TINY + bvh_rows((1, 5, 0.0), (2, 6 + 3 * 5, 0.0)))
    assert main(["simulate", "--bvh", str(take), "--pose", "side_on", "--duration-s", "3", "--sigma-px", "2",
                 "--out", str(tmp_path)]) == 0  # fmt: skip
    log = read_log(tmp_path / "still_side_on.jsonl")
    assert log.has_truth and log.meta["pose"] == "side_on" and log.meta["bvh"] == str(take)
    assert main(["replay", str(tmp_path / "still_side_on.jsonl"), "--out", str(tmp_path / "r")]) == 0
    out = capsys.readouterr().out
    assert "rigid floor" in out
    floor = json.loads((tmp_path / "r" / "metrics.json").read_text())["rigid_floor_median_px"]
    assert floor == pytest.approx(0.0, abs=1e-6)  # a still take: its one shape is the floor
    assert main(["simulate", "--bvh", str(tmp_path / "nosuch.bvh"), "--out", str(tmp_path)]) == 1
    assert "nosuch.bvh" in capsys.readouterr().err


@pytest.mark.parametrize(
    "argv",
    [["servo", "--pose", "nosuch"], ["servo", "--duration-s", "0"], ["bench", "servo", "--poses", "nosuch"],
     ["bench", "servo", "--duration-s", "nan"]],
)  # fmt: skip
def test_bad_servo_values_are_one_line_and_exit_2(argv, capsys):
    with pytest.raises(SystemExit) as exit_:
        main(argv)
    assert exit_.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("f2f-track: error:")


BAD_ARGS = [
    (["simulate", "nosuch", "--out", "{tmp}/o"], 2),
    (["simulate", "--rate-hz", "0", "--out", "{tmp}/o"], 2),
    (["simulate", "--rate-hz", "nan", "--out", "{tmp}/o"], 2),
    (["simulate", "--duration-s", "-1", "--out", "{tmp}/o"], 2),
    (["simulate", "--seed", "-1", "--out", "{tmp}/o"], 2),
    (["simulate", "--bvh", "x.bvh", "--pose", "nosuch", "--out", "{tmp}/o"], 2),
    (["simulate", "--bvh", "{tmp}/none.bvh", "--out", "{tmp}/o"], 1),
    (["simulate", "station_keeping", "--out", "{tmp}/afile"], 1),
    (["table1", "--frames", "0"], 2),
    (["table1", "--sigma-px", "nan"], 2),
    (["replay", "examples/data/side_on_10px.jsonl", "--standoff-m", "nan"], 2),
    (["replay", "examples/data/side_on_10px.jsonl", "--sigma-px", "0"], 2),
    (["replay", "{tmp}/none.jsonl"], 1),
    (["replay", "--out"], 2),
    (["bench", "tracker", "--duration-s", "0"], 2),
    (["bench", "tracker", "--rate-hz", "0"], 2),
    (["bench", "accuracy", "--sigma-px", "-1"], 2),
    (["bench", "accuracy", "--poses", "nosuch"], 2),
    (["bench", "servo", "--sigma-px", "0"], 2),
    (["bench", "servo", "--poses", "nosuch"], 2),
    (["servo", "--duration-s", "0"], 2),
    (["servo", "--bearing-deg", "inf"], 2),
    (["servo", "--pose", "nosuch"], 2),
    (["demo", "--images", "--duration-s", "0"], 2),
    (["import-dlc", "a.csv", "b.csv", "--out", "{tmp}"], 1),
    (["track", "--left", "{tmp}/nope", "--right", "{tmp}/nope", "--out", "{tmp}/t"], 1),
    (["nosuchcommand"], 2),
    (["replay", "{tmp}", "--workers", "0"], 2),
    (["replay", "{tmp}", "--workers", "two"], 2),
    (["replay", "{tmp}", "--scheduler", "serial"], 1),  # a folder without logs
    (["replay", "{tmp}/*.nomatch", "--scheduler", "serial"], 1),
    (["replay", "{tmp}", "--scheduler", "serial", "--reference", "{tmp}/afile"], 1),
    (["bench", "accuracy", "--workers", "-1"], 2),
    (["bench", "servo", "--workers", "0"], 2),
]


@pytest.mark.parametrize(("argv", "code"), BAD_ARGS, ids=[" ".join(a) for a, _ in BAD_ARGS])
def test_every_bad_argument_is_one_line_and_an_exit_code(tmp_path, capsys, argv, code):
    (tmp_path / "afile").write_text("x")
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    try:
        got = main(argv)
    except SystemExit as exc:
        got = exc.code
    err = capsys.readouterr().err
    assert got == code, err
    assert err.startswith("f2f-track: error: ") and err.count("\n") == 1 and "Traceback" not in err


def test_version_is_the_packages(capsys):
    from f2f_track import __version__

    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0 and capsys.readouterr().out.strip() == f"f2f-track {__version__}"


@pytest.mark.parametrize("suffix", [".csv", ".h5"])
def test_import_dlc_of_multi_animal_labelled_data_keeps_images_and_writes_no_rig(tmp_path, capsys, suffix):
    parts = list(KEYPOINTS)
    for view, dx in (("left", 0.0), ("right", -20.0)):
        cols = [(w, p, c) for w in ("d1", "d2") for p in parts for c in ("x", "y")]
        rows = [["scorer", "", "", *["me"] * len(cols)], ["individuals", "", "", *[w for w, _, _ in cols]],
                ["bodyparts", "", "", *[p for _, p, _ in cols]], ["coords", "", "", *[c for _, _, c in cols]]]
        for j in range(3):
            vals = [f"{100 + 10 * k + dx + j:.1f}" if c == "x" else f"{200 + 30 * k:.1f}"
                    for w in ("d1", "d2") for k, _ in enumerate(parts) for c in ("x", "y")]  # fmt: skip
            rows.append(["labeled-data", f"dive_{view}", f"img{j:04d}.png", *vals])
        (tmp_path / f"{view}.csv").write_text("\n".join(",".join(r) for r in rows) + "\n")
        if suffix == ".h5":
            pytest.importorskip("tables")
            from tests.dlc_h5 import csv_to_h5

            csv_to_h5(tmp_path / f"{view}.csv", tmp_path / f"{view}.h5")
    out = tmp_path / "log.jsonl"
    argv = ["import-dlc", str(tmp_path / f"left{suffix}"), str(tmp_path / f"right{suffix}"), "--out", str(out),
            "--rate-hz", "5"]  # fmt: skip
    assert main(argv) == 1 and "give the individual" in capsys.readouterr().err
    assert main([*argv, "--individual", "d2"]) in (0, None)
    log = read_log(out)
    assert len(log) == 3 and log.rig is None and log.images[2] == ("labeled-data/dive_left/img0002.png",
                                                                   "labeled-data/dive_right/img0002.png")
    assert log.left[1, 0, :2].tolist() == [101.0, 200.0] and log.right[1, 0, 0] == pytest.approx(81.0)
    capsys.readouterr()
    with pytest.raises(SystemExit):
        main(["import-dlc", "--help"])
    assert "default: none: the log carries no rig" in " ".join(capsys.readouterr().out.split())


def test_progress_ends_at_the_total_and_writes_whole_lines_when_redirected():
    import io

    from f2f_track.app.progress import Progress as _Progress

    class Tty(io.StringIO):
        def isatty(self):
            return True

    log = io.StringIO()  # redirected: no carriage returns, one line per label, at its end
    bar = _Progress(stream=log)
    for j in range(0, 148, 30):
        bar("rendered", j, 148)
    bar("tracked", 0)
    bar("tracked", 50)
    bar.end(77)
    assert log.getvalue().splitlines() == ["  rendered   [##############################] 148/148 frames",
                                           "  tracked    77 frames"]  # fmt: skip
    tty = Tty()
    bar = _Progress(stream=tty)
    for j in range(0, 148, 30):
        bar("rendered", j, 148)
    bar.end()
    shown = tty.getvalue()  # tqdm's bar, redrawn in place, closed at the total
    assert "\r" in shown and "rendered" in shown and "148/148" in shown.splitlines()[-1] and shown.endswith("\n")


def test_without_matplotlib_the_figures_are_refused_before_the_run_and_no_plots_works(sim_log, tmp_path, capsys,
                                                                                      monkeypatch):  # fmt: skip
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "matplotlib" else real(name, *a))
    out = tmp_path / "out"
    assert main(["replay", str(sim_log), "--out", str(out), "--method", "tracker"]) == 1
    assert "pip install 'f2f_track[plots]'" in capsys.readouterr().err and not out.exists()
    assert main(["replay", str(sim_log), "--out", str(out), "--method", "tracker", "--no-plots"]) in (0, None)
    assert (out / "metrics.json").is_file() and not (out / "error.png").exists()


def test_demo_images_scores_the_keypoints_found_and_counts_the_rest(tmp_path, capsys, monkeypatch):
    """Views where no person is found give NaN errors: the summary counts them, never 'nan px'."""
    import f2f_track.app.render_eval as render_eval

    real = render_eval.detect_dive

    def some_missed(*a, **kw):
        log, seconds, errors = real(*a, **kw)
        errors[:5] = np.nan
        return log, seconds, errors

    monkeypatch.setattr(render_eval, "detect_dive", some_missed)
    assert main(["demo", "--images", "--duration-s", "1", "--out", str(tmp_path), "--method", "tracker"]) in (0, None)
    line = next(x for x in capsys.readouterr().out.splitlines() if "visible in the renders" in x)
    n = int(line.split("on the ")[1].split()[0])
    assert f": {n - 5} found, mean error" in line and "nan" not in line
