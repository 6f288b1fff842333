"""The command line: demo, replay (logs and DeepLabCut pairs), simulate, table1, one-line errors.

Assumptions: logs written by `f2f-track simulate` carry their rig and ground truth; the shipped
demo logs are in examples/data/.
"""

import json

import pytest

from f2f_track.app.cli import main
from f2f_track.io.log import read_log


@pytest.fixture(scope="module")
def sim_log(tmp_path_factory):
    out = tmp_path_factory.mktemp("sim")
    assert main(["simulate", "station_keeping", "--duration-s", "4", "--sigma-px", "10", "--out", str(out)]) == 0
    return out / "station_keeping.jsonl"


def test_simulate_writes_a_log_with_truth_and_rig(sim_log, paper_rig):
    log = read_log(sim_log)
    assert log.has_truth and log.rig == paper_rig and 55 <= len(log) <= 60
    assert log.meta == {"scenario": "custom", "sigma_px": 10.0, "seed": 0, "rate_hz": 15.0}


def test_simulate_a_motion_capture_take_and_replay_it_against_both_truths(tmp_path, capsys):
    from tests.io.test_bvh import TINY
    from tests.io.test_bvh import _rows as bvh_rows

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
