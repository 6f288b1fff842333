"""The held setpoint and the tracker's IBVS command: no turn while the turn is ambiguous, a
slower twist while the orientation is uncertain.

Assumptions: left optical frame; twist (vx, vy, vz, wx, wy, wz); covariance rotation first.
"""

import numpy as np
import pytest

from f2f_track.anthropometry import mean_shape
from f2f_track.estimate import Estimate
from f2f_track.geometry.body import body_frame, invert_transform, transform_points
from f2f_track.ibvs.setpoint import held_setpoint, setpoint
from f2f_track.sim.poses import axis_rotation, canonical_body2cam
from f2f_track.tracker import IBVSConfig
from f2f_track.tracker.control import ibvs_damping, tracker_ibvs


def _estimate(rig, distance_m, yaw_deg, ambiguous=False, covariance=None):
    T = canonical_body2cam("upright_facing", distance_m)
    T[:3, :3] = axis_rotation(1, np.radians(yaw_deg)) @ T[:3, :3]
    P = transform_points(T, mean_shape())
    T = body_frame(P)
    S = transform_points(invert_transform(T), P)
    sp = setpoint(S, rig.left, 2.0)
    return Estimate(0.0, "tracking", T, S, sp.px, sp.norm, sp.depth_m, rig.left.project(P), P[:, 2], covariance,
                    orientation_ambiguous=ambiguous)  # fmt: skip


def test_held_setpoint_keeps_the_orientation_and_places_the_anchor(paper_rig):
    est = _estimate(paper_rig, 3.5, 35.0)
    held = held_setpoint(est.shape_body, est.body2cam[:3, :3], paper_rig.left, 2.0)
    np.testing.assert_allclose(held.body2cam[:3, :3], est.body2cam[:3, :3])
    np.testing.assert_allclose(held.P_cam.mean(axis=0), [0.0, 0.0, 2.0], atol=1e-12)
    at_standoff = _estimate(paper_rig, 2.0, 35.0)
    np.testing.assert_allclose(held.px, at_standoff.features_px, atol=0.5)  # the current view, nearer


def test_an_ambiguous_turn_is_held_the_robot_only_approaches(paper_rig):
    cfg = IBVSConfig(ibvs_damp_sigma_rad=0.0)
    turn = tracker_ibvs(_estimate(paper_rig, 3.5, 35.0), paper_rig.left, cfg).twist
    held = tracker_ibvs(_estimate(paper_rig, 3.5, 35.0, ambiguous=True), paper_rig.left, cfg).twist
    assert abs(turn[0]) > 0.3 and abs(turn[4]) > 0.1  # face to face needs an orbit: sideways and a pan
    assert held[2] > 0.3  # forward
    assert abs(held[0]) < 0.05 * abs(turn[0]) and abs(held[4]) < 0.05 * abs(turn[4])


def test_an_uncertain_orientation_slows_the_turn_not_the_approach(paper_rig):
    sd = np.radians(20.0)
    cov = np.diag([sd**2, (sd / 2) ** 2, 0.01, 1e-4, 1e-4, 1e-4])
    assert ibvs_damping(cov, np.radians(10.0)) == pytest.approx(0.25)
    assert ibvs_damping(cov, 0.0) == 1.0 and ibvs_damping(None, 0.2) == 1.0
    cfg = IBVSConfig()
    sure = tracker_ibvs(_estimate(paper_rig, 3.5, 35.0, covariance=cov * 0.01), paper_rig.left, cfg).twist
    unsure = tracker_ibvs(_estimate(paper_rig, 3.5, 35.0, covariance=cov), paper_rig.left, cfg).twist
    held = tracker_ibvs(_estimate(paper_rig, 3.5, 35.0, ambiguous=True), paper_rig.left, cfg).twist
    np.testing.assert_allclose(unsure, held + 0.25 * (sure - held), atol=1e-12)
    assert unsure[2] > 0.9 * sure[2]  # the approach keeps (nearly) its speed
