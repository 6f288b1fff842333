"""The command line: output of the demo and one-line errors."""

import pytest

from f2f_track.cli import main
from f2f_track.demo import run_demo


def test_demo_tracker_beats_per_frame(paper_rig):
    (r,) = run_demo(paper_rig, scenarios=("station_keeping",), sigmas_px=(10.0,), duration_s=6.0)
    tracker, kalman, per_frame = r.summaries
    assert (tracker.method, per_frame.method) == ("tracker", "per-frame")
    assert tracker.availability > 0.99 > per_frame.availability
    assert tracker.err_median_px < kalman.err_median_px < per_frame.err_median_px


def test_demo_prints_table(capsys):
    assert main(["demo", "--duration-s", "3"]) == 0
    out = capsys.readouterr().out.strip().splitlines()
    assert "summed setpoint error" in out[1] and len(out) == 3 + 4 * 4
    assert sum(line.split()[2] == "tracker" for line in out[3:]) == 4


def test_package_error_is_one_line(capsys, tmp_path):
    assert main(["demo", "--rig", str(tmp_path / "missing.yaml")]) == 1
    err = capsys.readouterr().err.strip()
    assert err.startswith("f2f-track: error: file ") and "missing.yaml" in err and "\n" not in err


def test_unknown_command_exits_2():
    with pytest.raises(SystemExit) as info:
        main(["fly"])
    assert info.value.code == 2
