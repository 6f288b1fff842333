"""The command line: demo, replay (logs and DeepLabCut pairs), simulate, table1, one-line errors.

Assumptions: logs written by `f2f-track simulate` carry their rig and ground truth; the shipped
demo logs are in examples/data/.
"""

import json

import numpy as np
import pytest

from f2f_track.app.cli import main
from f2f_track.app.demo import DEMO_LOGS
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
