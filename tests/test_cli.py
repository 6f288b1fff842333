"""The command line: output of the demo and one-line errors."""

import pytest

from f2f_track.cli import main
from f2f_track.demo import run_per_frame_demo


def test_demo_errors_grow_with_noise(paper_rig):
    rows = run_per_frame_demo(paper_rig, sigmas_px=(0.0, 2.0, 10.0), duration_s=4.0)
    assert rows[0].available == rows[0].frames and rows[0].err_median_px < 1e-6
    assert 1.0 < rows[1].err_median_px < rows[2].err_median_px
    assert rows[2].available < rows[1].available


def test_demo_prints_table(capsys):
    assert main(["demo", "--duration-s", "2"]) == 0
    out = capsys.readouterr().out
    assert "summed setpoint err px" in out and len(out.strip().splitlines()) == 5


def test_package_error_is_one_line(capsys, tmp_path):
    assert main(["demo", "--rig", str(tmp_path / "missing.yaml")]) == 1
    err = capsys.readouterr().err.strip()
    assert err.startswith("f2f-track: error: file ") and "missing.yaml" in err and "\n" not in err


def test_unknown_command_exits_2():
    with pytest.raises(SystemExit) as info:
        main(["fly"])
    assert info.value.code == 2
