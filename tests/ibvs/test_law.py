"""IBVS: interaction matrix against numerical derivatives, and a servo loop that converges.

Assumptions: camera twist (v, w) in the camera frame moves a static point as dP/dt = -v - w x P.
"""

import cv2
import numpy as np
import pytest

from f2f_track import per_frame_setpoint
from f2f_track.anthropometry import mean_shape
from f2f_track.geometry.body import transform_points
from f2f_track.ibvs import ibvs_command, ibvs_twist, interaction_matrix
from f2f_track.ibvs.setpoint import setpoint
from f2f_track.sim.frames import project_stereo
from f2f_track.sim.poses import canonical_body2cam


def _features(P):
    return P[:, :2] / P[:, 2:], P[:, 2]


def _move(P, twist, dt):
    """Points in the camera frame after the camera moves with ``twist`` for ``dt``."""
    R = cv2.Rodrigues(twist[3:] * dt)[0]  # camera rotation over dt
    return (P - twist[:3] * dt) @ R  # R^T (P - t), row-wise


def test_interaction_matrix_matches_numerical_derivative(rng):
    P = np.column_stack([rng.uniform(-0.5, 0.5, (6, 2)), rng.uniform(1.0, 3.0, 6)])
    xy, Z = _features(P)
    L = interaction_matrix(xy, Z)
    h = 1e-6
    for j in range(6):
        twist = np.zeros(6)
        twist[j] = 1.0
        plus, minus = _features(_move(P, twist, h))[0], _features(_move(P, twist, -h))[0]
        np.testing.assert_allclose(L[:, j], ((plus - minus) / (2 * h)).reshape(-1), atol=1e-6)


@pytest.mark.parametrize("interaction", ["current", "desired", "mean"])
def test_servo_loop_converges(interaction):
    shape = mean_shape()
    goal = transform_points(canonical_body2cam("upright_facing", 2.0), shape)
    start = canonical_body2cam("upright_facing", 2.6)
    start[:3, :3] = cv2.Rodrigues(np.array([0.05, 0.35, -0.05]))[0] @ start[:3, :3]
    start[:3, 3] += (0.25, -0.1, 0)
    P = transform_points(start, shape)
    xy_star, Z_star = _features(goal)
    e0 = np.linalg.norm(_features(P)[0] - xy_star)
    for _ in range(200):
        xy, Z = _features(P)
        twist, error, _ = ibvs_twist(xy, Z, xy_star, Z_star, gain=0.5, interaction=interaction)
        P = _move(P, twist, 0.1)
    assert np.linalg.norm(_features(P)[0] - xy_star) < 1e-3 * e0
    np.testing.assert_allclose(P, goal, atol=1e-3)  # six points fix the pose: the camera faces the diver


def test_masked_axes_are_zero_and_the_rest_least_squares(rng):
    P = np.column_stack([rng.uniform(-0.3, 0.3, (6, 2)), rng.uniform(1.5, 2.5, 6)])
    xy, Z = _features(P)
    xy_star = xy + rng.normal(0, 0.02, xy.shape)
    dof = [True, True, True, False, True, False]  # surge, sway, heave and yaw (camera y) only
    twist, error, L = ibvs_twist(xy, Z, xy_star, Z, gain=0.8, interaction="current", dof=dof)
    assert twist[3] == 0 and twist[5] == 0
    expected = np.linalg.lstsq(L[:, [0, 1, 2, 4]], -0.8 * error, rcond=None)[0]
    np.testing.assert_allclose(twist[[0, 1, 2, 4]], expected, atol=1e-12)


def test_command_from_estimate_is_zero_at_the_setpoint(paper_rig):
    shape = mean_shape()
    at_goal = transform_points(setpoint(shape, paper_rig.left, 2.0).body2cam, shape)
    est = per_frame_setpoint(paper_rig, *project_stereo(paper_rig, at_goal), standoff_m=2.0)
    cmd = ibvs_command(est, paper_rig.left)
    assert cmd.error.shape == (12,) and cmd.L.shape == (12, 6)
    np.testing.assert_allclose(cmd.twist, 0, atol=1e-9)
    away = transform_points(canonical_body2cam("upright_facing", 3.0), shape)
    cmd = ibvs_command(per_frame_setpoint(paper_rig, *project_stereo(paper_rig, away), standoff_m=2.0), paper_rig.left)
    assert cmd.twist[2] > 0.05  # too far: move forward along the optical axis


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"Z": np.array([2.0, 2, 0, 2, 2, 2])}, r"features\[2\]"),
        ({"xy": np.full((6, 2), np.nan)}, r"features\[0\]"),
        ({"interaction": "both"}, "interaction"),
        ({"gain": -1.0}, "gain"),
        ({"dof": [False] * 6}, "dof"),
        ({"xy": np.zeros((3, 2)), "Z": np.ones(3), "xy_star": np.zeros((3, 2)), "Z_star": np.ones(3)}, "too few"),
    ],
)
def test_bad_input(kwargs, match):
    args = {"xy": np.zeros((6, 2)), "Z": np.full(6, 2.0), "xy_star": np.zeros((6, 2)), "Z_star": np.full(6, 2.0)}
    with pytest.raises(ValueError, match=match):
        ibvs_twist(**(args | kwargs))


def test_each_interaction_is_built_at_its_own_features_and_depths(rng):
    """``current``: L at s and Z; ``desired``: at s* and Z*; ``mean``: the average of the two
    (Chaumette & Hutchinson 2006), each with its own depths; the twist is -gain pinv(L) e."""
    P = np.column_stack([rng.uniform(-0.3, 0.3, (6, 2)), rng.uniform(1.5, 2.5, 6)])
    xy, Z = _features(P)
    xy_star, Z_star = xy + rng.normal(0, 0.05, xy.shape), Z + rng.uniform(0.5, 1.0, 6)
    L_cur, L_des = interaction_matrix(xy, Z), interaction_matrix(xy_star, Z_star)
    e = (xy - xy_star).reshape(-1)
    for interaction, L in (("current", L_cur), ("desired", L_des), ("mean", 0.5 * (L_cur + L_des))):
        twist, error, got = ibvs_twist(xy, Z, xy_star, Z_star, gain=0.7, interaction=interaction)
        np.testing.assert_allclose(got, L, atol=1e-12)
        np.testing.assert_allclose(error, e, atol=1e-15)
        np.testing.assert_allclose(twist, -0.7 * np.linalg.pinv(L) @ e, atol=1e-12)
    assert np.abs(L_cur - L_des).max() > 0.1  # the three differ: a swapped depth or feature shows


def test_the_interaction_matrix_is_the_image_motion_of_a_camera_twist(rng):
    """ds/dt = L v: a point's normalised image motion, finite-differenced over a small camera
    motion, against L times the twist (camera frame, linear then angular)."""
    from f2f_track.geometry.se3 import exp_twist

    P = np.column_stack([rng.uniform(-0.4, 0.4, (6, 2)), rng.uniform(1.0, 3.0, 6)])
    v = rng.normal(0, 1, 6)
    dt = 1e-6
    T = exp_twist(v, dt)  # the camera's new pose in its old frame
    P_new = (P - T[:3, 3]) @ T[:3, :3]  # the points in the moved camera's frame
    ds = ((P_new[:, :2] / P_new[:, 2:]) - (P[:, :2] / P[:, 2:])).reshape(-1) / dt
    np.testing.assert_allclose(interaction_matrix(P[:, :2] / P[:, 2:], P[:, 2]) @ v, ds, rtol=1e-4, atol=1e-5)


_ARGS = {"xy": np.zeros((6, 2)), "Z": np.full(6, 2.0), "xy_star": np.zeros((6, 2)), "Z_star": np.full(6, 2.0)}


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"xy": np.zeros((6, 3))}, r"^features: expected features \(N, 2\)"),
    ({"xy": np.zeros(12)}, r"^features: expected"),
    ({"Z": np.full(5, 2.0)}, r"^features: expected"),
    ({"xy_star": np.zeros((6, 3))}, r"^setpoint: expected"),
    ({"Z_star": np.array([2.0, 2, 2, 2, -1, 2])}, r"^setpoint\[4\]: "),
    ({"xy": np.array([[0.0, 0]] * 5 + [[0.0, np.inf]])}, r"^features\[5\]: "),
    ({"gain": 0.0}, "gain must be positive"),
    ({"gain": np.inf}, "gain must be positive"),
])  # fmt: skip
def test_bad_features_and_setpoints_are_named_with_their_index(kwargs, match):
    with pytest.raises(ValueError, match=match):
        ibvs_twist(**(_ARGS | kwargs))
    with pytest.raises(ValueError, match=r"^features"):
        interaction_matrix(np.zeros((6, 3)), np.ones(6))


@pytest.mark.parametrize(("n_axes", "fewest"), [(6, 4), (5, 3), (4, 2), (3, 2), (2, 1), (1, 1)])
def test_the_fewest_points_that_servo_each_number_of_axes(rng, n_axes, fewest):
    """Six axes need four points (three leave the pose ambiguous); fewer axes need 2N >= axes."""
    dof = [True] * n_axes + [False] * (6 - n_axes)
    for n in (fewest, fewest + 1):
        xy = rng.uniform(-0.3, 0.3, (n, 2))
        twist, _, _ = ibvs_twist(xy, np.full(n, 2.0), xy + 0.01, np.full(n, 2.0), dof=dof)
        assert np.isfinite(twist).all() and not twist[n_axes:].any()
    with pytest.raises(ValueError, match="too few"):
        ibvs_twist(np.zeros((fewest - 1, 2)), np.full(fewest - 1, 2.0), np.zeros((fewest - 1, 2)),
                   np.full(fewest - 1, 2.0), dof=dof)  # fmt: skip


def test_the_default_gain_is_a_half_and_dof_may_be_zeros_and_ones(rng):
    P = np.column_stack([rng.uniform(-0.3, 0.3, (6, 2)), rng.uniform(1.5, 2.5, 6)])
    xy, Z = _features(P)
    xy_star = xy + 0.02
    default, error, L = ibvs_twist(xy, Z, xy_star, Z)
    np.testing.assert_allclose(default, -0.5 * np.linalg.pinv(L) @ error, atol=1e-12)
    as_ints = ibvs_twist(xy, Z, xy_star, Z, dof=[1, 1, 1, 0, 1, 0])[0]
    as_bools = ibvs_twist(xy, Z, xy_star, Z, dof=[True, True, True, False, True, False])[0]
    np.testing.assert_array_equal(as_ints, as_bools)


def test_an_estimates_command_takes_the_gain_and_the_axes(paper_rig):
    shape = mean_shape()
    away = transform_points(canonical_body2cam("upright_facing", 3.0), shape)
    est = per_frame_setpoint(paper_rig, *project_stereo(paper_rig, away), standoff_m=2.0)
    default = ibvs_command(est, paper_rig.left)
    np.testing.assert_allclose(ibvs_command(est, paper_rig.left, gain=1.0).twist, 2 * default.twist, atol=1e-12)
    dof = [True, True, True, False, True, False]
    masked = ibvs_command(est, paper_rig.left, dof=dof)
    assert masked.twist[3] == masked.twist[5] == 0.0 and default.twist[3] != 0.0
    np.testing.assert_array_equal(masked.twist, ibvs_twist(paper_rig.left.undistort(est.features_px), est.depth_m,
                                                           est.setpoint_norm, est.setpoint_depth_m, dof=dof)[0])  # fmt: skip
