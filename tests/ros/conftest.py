"""What the ROS tests share: a rendered dive recorded as a bag."""

from __future__ import annotations

import dataclasses

import pytest

N_FRAMES = 30


@pytest.fixture(scope="module")
def dive_bag(tmp_path_factory, paper_rig):
    """A rendered hovering dive as a rosbag2 (MCAP): images and camera_info of both cameras."""
    from f2f_track.ros.bag import write_stereo_bag
    from f2f_track.sim.detector import DetectorModel
    from f2f_track.sim.scenarios import SCENARIOS, make_scenario
    from f2f_track.sim.scenes import scenario_frames

    spec = dataclasses.replace(SCENARIOS["station_keeping"], duration_s=N_FRAMES / 15.0)
    sc = make_scenario(spec, paper_rig, DetectorModel(), seed=3)
    path = tmp_path_factory.mktemp("bags") / "dive"
    assert write_stereo_bag(path, scenario_frames(sc, seed=3), paper_rig) == N_FRAMES
    return path
