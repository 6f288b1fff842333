"""Many logs and the bench sweeps on Dask: the same results as a serial run, in input order."""

import json

import pytest

pytest.importorskip("distributed")

from f2f_track.app.cli import main


def test_bench_servo_grid_in_parallel_equals_the_serial_run(tmp_path, capsys):
    argv = ["bench", "servo", "--poses", "upright_facing", "side_on", "--sigma-px", "10", "--duration-s", "2",
            "--camera-motion", "none"]  # fmt: skip
    assert main([*argv, "--scheduler", "serial", "--json", str(tmp_path / "s.json")]) == 0
    assert main([*argv, "--workers", "2", "--json", str(tmp_path / "p.json")]) == 0
    s, p = (json.loads((tmp_path / f).read_text()) for f in ("s.json", "p.json"))
    assert len(s) == 2 * 4 and s == p
