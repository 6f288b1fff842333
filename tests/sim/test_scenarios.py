"""Scenarios: ground truth is consistent and the timestamps behave like a real camera's."""

import numpy as np
import pytest

from f2f_track import per_frame_setpoint
from f2f_track.geometry.body import body_frame, transform_points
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


def test_box_occluder_hides_by_line_of_sight_per_view(paper_rig):
    from f2f_track.sim.scenarios import BoxOccluder

    box = BoxOccluder(depth_m=1.0, width_m=0.2, height_m=0.2, x0_m=0.0, x1_m=1.0, t0_s=0.0, t1_s=1.0)
    P = np.array(
        [[0.0, 0.0, 2.0], [0.0, 0.0, 0.5], [0.5, 0.0, 2.0], [0.25, 0.0, 2.0], [0.0, 0.3, 2.0], [0.0, 0.0, 4.0]]
    )
    left, right = box.hidden(0.0, P, paper_rig)  # box centred on the left optical axis at 1 m
    # behind it on the axis: hidden; in front of it: not; off to the side or above: not
    assert left.tolist() == [True, False, False, False, False, True]
    # the right camera sits 9.1 cm to the right: its line of sight to x = 0.25 m at 2 m crosses the
    # box plane at x = 0.17 m (outside, 0.1 m half-width), its sight of x = 0 at 2 m at 0.046 m (inside)
    assert right.tolist() == [True, False, False, False, False, True]
    P2 = np.array([[0.15, 0.0, 2.0]] * 6)  # left sight crosses at 0.075 (in), right at 0.12 (out)
    left2, right2 = box.hidden(0.0, P2, paper_rig)
    assert left2.all() and not right2.any()
    assert not any(m.any() for m in box.hidden(1.5, P, paper_rig))  # after the sweep


def test_hidden_and_absent_keypoints(paper_rig):
    from f2f_track.sim.scenarios import Hide, ScenarioSpec

    spec = ScenarioSpec(duration_s=2.0, occluders=(Hide(("neck",), 0.5, 1.0, ("right",)),
                                                   Hide(("left_hip", "right_hip"), 1.0, 1.5, absent=True)))  # fmt: skip
    sc = make_scenario(spec, paper_rig, seed=2)
    t = sc.t_s
    in_neck = (t >= 0.5) & (t < 1.0)
    assert not sc.visible_right[in_neck, 1].any() and sc.visible_left[in_neck, 1].all()
    assert (sc.right[in_neck, 1, 2] <= 0.15).all()  # the occluded guess: a low likelihood
    in_hips = (t >= 1.0) & (t < 1.5)
    assert np.isnan(sc.left[in_hips][:, 4:]).all() and np.isnan(sc.right[in_hips][:, 4:]).all()
    assert not np.isnan(sc.left[~in_hips][:, 4:]).any()
