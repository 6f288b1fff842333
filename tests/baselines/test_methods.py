"""The estimators by name behind one interface, and the frames each refused.

Assumptions: detections (6, 3) (u_px, v_px, likelihood) in KEYPOINTS order; the example rig.
"""

import pytest

from f2f_track import Tracker
from f2f_track.anthropometry import mean_shape
from f2f_track.baselines.kalman import KalmanBaseline
from f2f_track.baselines.methods import METHODS, PerFrameMethod, make_method, rejected_count
from f2f_track.geometry.body import transform_points
from f2f_track.sim.frames import project_stereo
from f2f_track.sim.poses import canonical_body2cam


def test_each_name_makes_its_estimator_with_the_settings_given(paper_rig):
    kinds = {"tracker": Tracker, "kalman": KalmanBaseline, "per-frame": PerFrameMethod}
    for name in METHODS:
        assert isinstance(make_method(name, paper_rig, standoff_m=1.5, sigma_px=3.0), kinds[name])
    assert make_method("tracker", paper_rig, 1.5, 3.0, lag_s=1.0).config.smoother.lag_s == 1.0
    assert make_method("tracker", paper_rig, 1.5, 3.0).config.ibvs.standoff_m == 1.5
    with pytest.raises(ValueError, match="method must be one of"):
        make_method("oracle", paper_rig)


def test_the_per_frame_method_answers_a_good_frame_and_counts_a_malformed_one(paper_rig):
    left, right = project_stereo(paper_rig, transform_points(canonical_body2cam("upright_facing", 2.5), mean_shape()))
    method = make_method("per-frame", paper_rig)
    est = method.update(0.0, left, right)
    assert est is not None and est.status == "tracking" and rejected_count(method) == 0
    assert method.update(0.1, left[:5], right) is None and rejected_count(method) == 1


@pytest.mark.parametrize("name", ["tracker", "kalman"])
def test_the_streaming_methods_count_what_their_gate_refused(paper_rig, name):
    left, right = project_stereo(paper_rig, transform_points(canonical_body2cam("upright_facing", 2.5), mean_shape()))
    method = make_method(name, paper_rig)
    method.update(0.0, left, right)
    method.update(0.0, left, right)  # not after the last
    method.update(float("nan"), left, right)
    assert rejected_count(method) == 2
