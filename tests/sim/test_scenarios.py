"""Scenarios: ground truth is consistent and the timestamps behave like a real camera's."""

import numpy as np
import pytest

from f2f_track import per_frame_setpoint
from f2f_track.body import body_frame, transform_points
from f2f_track.sim.detector import DetectorModel
from f2f_track.sim.scenarios import SCENARIOS, make_scenario

PERFECT = DetectorModel(sigma_px=0.0, outlier_rate=0, swap_rate=0, dropout_rate=0, side_on_cos=0, away_cos=2)


@pytest.mark.parametrize("name", SCENARIOS)
def test_ground_truth_is_consistent(paper_rig, name):
    sc = make_scenario(name, paper_rig, seed=3)
    j = len(sc.t_s) // 2
    np.testing.assert_allclose(transform_points(sc.body2cam[j], sc.shape_body[j]), sc.P_cam[j], atol=1e-12)
    np.testing.assert_allclose(body_frame(sc.P_cam[j]), sc.body2cam[j], atol=1e-12)
    dt = np.diff(sc.t_s)
    assert (dt > 0).all() and dt.std() > 0  # jittered, strictly increasing
    assert len(sc.t_s) < SCENARIOS[name].duration_s * SCENARIOS[name].rate_hz  # some frames dropped


def test_seeded(paper_rig):
    a, b = make_scenario("side_on", paper_rig, seed=5), make_scenario("side_on", paper_rig, seed=5)
    np.testing.assert_array_equal(a.left, b.left)
    assert not np.array_equal(a.left, make_scenario("side_on", paper_rig, seed=6).left)


def test_perfect_detector_gives_exact_per_frame_setpoints(paper_rig):
    sc = make_scenario("station_keeping", paper_rig, PERFECT, seed=1)
    truth = sc.true_setpoint_px(2.0)
    for j in range(0, len(sc.t_s), 40):
        est = per_frame_setpoint(paper_rig, sc.left[j], sc.right[j], 2.0)
        np.testing.assert_allclose(est.setpoint_px, truth[j], atol=1e-6)


def test_side_on_hides_far_side_for_seconds(paper_rig):
    sc = make_scenario("side_on", paper_rig, seed=2)
    hidden = ~sc.visible_left[:, 3] & ~sc.visible_left[:, 5]
    assert np.ptp(sc.t_s[hidden]) > 5.0
