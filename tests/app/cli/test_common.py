"""The command line: demo, replay (logs and DeepLabCut pairs), simulate, table1, one-line errors.

Assumptions: logs written by `f2f-track simulate` carry their rig and ground truth; the shipped
demo logs are in examples/data/.
"""


import numpy as np
import pytest

from f2f_track.app.cli import main
from f2f_track.io import save_rig
from f2f_track.io.log import read_log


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
