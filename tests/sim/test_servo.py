"""The closed-loop simulator: vehicle kinematics, the loop with perfect perception, metrics.

Assumptions: world = the left optical frame at the start (x right, y down, z forward); vehicle
FRD; twists (vx, vy, vz, wx, wy, wz) in each frame's own axes (docs/conventions.md).
"""

import numpy as np
import pytest

from f2f_track.sim.detector import DetectorModel
from f2f_track.sim.servo import CAM2VEHICLE_FORWARD, ServoSpec, Vehicle, run_servo, summarize_servo, twist_to_vehicle

from ..conftest import REPO


def test_forward_camera_twist_maps_onto_the_vehicle_axes():
    # optical z forward = vehicle x; optical x right = vehicle y; optical y down = vehicle z
    np.testing.assert_allclose(
        twist_to_vehicle(np.array([0, 0, 0.2, 0, 0, 0]), CAM2VEHICLE_FORWARD), [0.2, 0, 0, 0, 0, 0]
    )
    np.testing.assert_allclose(
        twist_to_vehicle(np.array([0.1, 0, 0, 0, 0, 0]), CAM2VEHICLE_FORWARD), [0, 0.1, 0, 0, 0, 0]
    )
    # a pan of the camera (about optical y = vehicle z) at 0.3 m ahead of the vehicle origin: the
    # vehicle yaws and slides so that the camera turns in place
    v = twist_to_vehicle(np.array([0, 0, 0, 0, 0.5, 0]), CAM2VEHICLE_FORWARD)
    np.testing.assert_allclose(v, [0, -0.15, 0, 0, 0, 0.5], atol=1e-12)


def test_vehicle_limits_speed_rate_acceleration_and_axes():
    veh = Vehicle(cam2vehicle=np.eye(4), dof=(True, True, True, False, False, True))
    v = veh.command(np.array([2.0, 0.0, 2.0, 1.0, 1.0, 1.0]))
    assert np.linalg.norm(v[:3]) == pytest.approx(0.5) and np.linalg.norm(v[3:]) <= 0.5 + 1e-12
    assert v[3] == v[4] == 0.0  # roll and pitch not actuated
    np.testing.assert_allclose(v / v[0], [1.0, 0.0, 1.0, 0.0, 0.0, 0.5])  # one scale: the direction is kept
    step = veh.accelerate(np.zeros(6), np.full(6, 10.0), 0.1)
    np.testing.assert_allclose(step, 0.1)  # 1 m/s^2 and 1 rad/s^2 over 0.1 s
    with pytest.raises(ValueError, match="cam2vehicle"):
        Vehicle(cam2vehicle=np.diag([1.0, 1.0, 2.0, 1.0]))
    with pytest.raises(ValueError, match="pose"):
        ServoSpec(pose="cartwheel")


def test_perfect_perception_reaches_face_to_face_and_keeps_its_distance(paper_rig):
    spec = ServoSpec(duration_s=20.0)
    run = run_servo("perfect", paper_rig, spec, seed=1)
    s = summarize_servo(run)
    assert s.converged and s.face_frac_second_half == 1.0
    assert 1.5 < s.min_distance_m < 3.6 and s.out_of_view_frames == 0
    assert s.final_pos_err_m < 0.3 and s.final_facing_err_deg < 20.0
    assert s.twist_err_lin_m_per_s == 0.0  # it is its own reference
    speed = np.linalg.norm(np.diff(run.cam2world[:, :3, 3], axis=0), axis=1) * spec.rate_hz
    assert speed.max() < 0.5 + 0.3 * 0.5 + 1e-6  # the camera sits 0.3 m off the vehicle origin
    assert run.pos_err_m[0] > 1.4 and run.facing_err_deg[0] > 30.0  # it started far and off to the side


def test_tracker_in_the_loop_at_2px_with_and_without_camera_motion(paper_rig):
    for camera_motion in ("none", "odometry"):
        spec = ServoSpec(duration_s=20.0, detector=DetectorModel(sigma_px=2.0), camera_motion=camera_motion)
        run = run_servo("tracker", paper_rig, spec, seed=1)
        s = summarize_servo(run)
        assert s.converged, camera_motion
        assert s.min_distance_m > 1.0
        assert run.rejected_motion == 0


def test_a_track_started_in_the_mirrored_turn_is_found_out_and_restarted(paper_rig):
    """At 10 px and 3.5 m the first initialisation of this seed picks the mirrored turn (83
    degrees off, when written; seeds 1-15 give one such start since the symmetry prior); the
    mirror test holds the turn, re-initialises, and the estimate comes right before the robot has
    turned far the wrong way."""
    spec = ServoSpec(duration_s=12.0, detector=DetectorModel(sigma_px=10.0), camera_motion="odometry")
    run = run_servo("tracker", paper_rig, spec, seed=9)
    first = np.flatnonzero(np.isfinite(run.est_facing_err_deg))[0]
    assert run.est_facing_err_deg[first] > 45.0  # started in the mirror
    assert run.stats["mirror_flips"] >= 1
    assert np.nanmedian(run.est_facing_err_deg[-45:]) < 25.0
    assert run.facing_err_deg.max() < 60.0  # the robot never swung far the wrong way (it starts 35 off)


def test_the_loop_runs_on_rendered_images_through_the_shipped_detector(paper_rig):
    from f2f_track.detect import load_detector

    model = load_detector(REPO / "models" / "f2f_diver_small.onnx")
    spec = ServoSpec(duration_s=2.0)
    run = run_servo("tracker", paper_rig, spec, seed=1, keypoint_model=model)
    assert run.stats["stereo_factors"] > 100  # the network's keypoints reached the graph
    assert (run.status == "tracking").sum() > 5 and np.isfinite(run.twist).all()


def test_a_loop_on_images_does_not_start_from_the_regions_of_the_run_before(paper_rig):
    from f2f_track.detect import load_detector

    model = load_detector()  # MoveNet: each view follows its region from frame to frame
    spec = ServoSpec(duration_s=1.0)
    first = run_servo("tracker", paper_rig, spec, seed=1, keypoint_model=model)
    assert model._rois  # the stream left its regions behind
    again = run_servo("tracker", paper_rig, spec, seed=1, keypoint_model=model)
    assert np.array_equal(first.twist, again.twist, equal_nan=True)
