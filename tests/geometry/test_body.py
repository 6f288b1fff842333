"""Body frame, anti-alignment (Kabsch vs closed form) and the setpoint.

Assumptions: body x to the diver's right, y toward the hips, z out of the chest; facing the
camera means body2cam rotation = Ry(pi) = diag(-1, 1, -1).
"""

import cv2
import numpy as np
import pytest

from f2f_track import KeypointError
from f2f_track.anthropometry import mean_shape
from f2f_track.geometry.body import (
    FACING_ROTATION,
    alignment_vector,
    anti_alignment,
    anti_alignment_kabsch,
    body_frame,
    facing_body2cam,  # fmt: skip
    invert_transform,
    kabsch,
    transform_points,
)
from f2f_track.sim.poses import CANONICAL_POSES, canonical_body2cam


def _random_rotation(rng):
    return cv2.Rodrigues(rng.normal(size=3))[0]


def test_axes_as_defined(rng):
    P = mean_shape() + rng.normal(0, 0.03, (6, 3))
    T = body_frame(P)
    x, y, z, o = T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3]
    ls, rs, lh, rh, n = P[2], P[3], P[4], P[5], P[1]
    m = np.cross(ls - lh, n - lh) + np.cross(n - rh, rs - rh)
    np.testing.assert_allclose(z, m / np.linalg.norm(m), atol=1e-12)
    np.testing.assert_allclose(o, P.mean(axis=0), atol=1e-12)
    hip_dir = 0.5 * (lh + rh) - o
    assert abs(y @ z) < 1e-12 and np.linalg.norm(y) == pytest.approx(1, abs=1e-12)
    assert np.linalg.norm(np.cross(np.cross(hip_dir, z), np.cross(y, z))) < 1e-12 and y @ hip_dir > 0
    np.testing.assert_allclose(x, np.cross(y, z), atol=1e-12)
    assert np.linalg.det(T[:3, :3]) == pytest.approx(1, abs=1e-12)


@pytest.mark.parametrize("pose", CANONICAL_POSES)
def test_canonical_pose_recovered_exactly(pose):
    T_true = canonical_body2cam(pose, 2.0)
    T = body_frame(transform_points(T_true, mean_shape()))
    np.testing.assert_allclose(T, T_true, atol=1e-12)


def test_facing_diver_points_at_camera():
    P = transform_points(canonical_body2cam("upright_facing", 2.0), mean_shape())
    np.testing.assert_allclose(alignment_vector(P), [0, 0, -1], atol=1e-12)
    np.testing.assert_allclose(body_frame(P)[:3, :3], FACING_ROTATION, atol=1e-12)


def test_kabsch_matches_closed_form(rng):
    for _ in range(50):
        R = _random_rotation(rng)
        np.testing.assert_allclose(anti_alignment_kabsch(R), anti_alignment(R), atol=1e-12)
        np.testing.assert_allclose(anti_alignment(R) @ R, FACING_ROTATION, atol=1e-12)


def test_kabsch_recovers_rotation_from_points(rng):
    R = _random_rotation(rng)
    A = rng.normal(size=(10, 3))
    np.testing.assert_allclose(kabsch(A, A @ R.T), R, atol=1e-12)


def test_degenerate_torso_raises():
    P = np.zeros((6, 3))
    P[:, 0] = np.arange(6)  # collinear
    with pytest.raises(KeypointError, match="degenerate"):
        body_frame(P)
    with pytest.raises(KeypointError, match="not finite"):
        body_frame(np.full((6, 3), np.nan))


def test_invert_transform(rng):
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = _random_rotation(rng), rng.normal(size=3)
    np.testing.assert_allclose(invert_transform(T) @ T, np.eye(4), atol=1e-12)


def test_shape_too_large_for_the_standoff_is_a_geometry_error():
    from f2f_track import GeometryError

    shape = mean_shape()
    shape[5, 2] += 3.0  # a keypoint 3 m in front of the chest: behind the camera when facing it
    with pytest.raises(GeometryError, match="behind the camera"):
        facing_body2cam(shape, 2.0)


def test_the_body_frame_and_the_setpoint_move_with_the_body():
    """Equivariance, for any body shape and any rigid motion T: ``body_frame(T P) = T body_frame(P)``,
    so the body-frame shape and the setpoint made from it are the same wherever the body is."""
    from hypothesis import given, settings
    from hypothesis import strategies as st

    from f2f_track.geometry.se3 import so3_exp
    from f2f_track.ibvs.setpoint import setpoint
    from f2f_track.io import load_rig
    from f2f_track.sim.scenarios import sample_shape

    from ..conftest import CALIB

    camera = load_rig(CALIB / "paper_640x480.yaml").left
    vec = st.tuples(st.floats(-3.0, 3.0), st.floats(-3.0, 3.0), st.floats(-3.0, 3.0))

    @settings(max_examples=80, deadline=None, derandomize=True)
    @given(st.integers(0, 10_000), vec, vec)
    def check(seed, w, t):
        P = transform_points(canonical_body2cam("upright_facing", 2.5), sample_shape(np.random.default_rng(seed)))
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = so3_exp(w), t
        B, TB = body_frame(P), body_frame(transform_points(T, P))
        np.testing.assert_allclose(TB, T @ B, atol=1e-9)
        shape, moved_shape = (transform_points(invert_transform(F), Q) for F, Q in ((B, P), (TB, transform_points(T, P))))
        np.testing.assert_allclose(moved_shape, shape, atol=1e-9)
        np.testing.assert_allclose(setpoint(moved_shape, camera, 2.0).px, setpoint(shape, camera, 2.0).px, atol=1e-6)

    check()


def _shape_in_its_body_frame():
    S = mean_shape()
    return transform_points(invert_transform(body_frame(S)), S)


@pytest.mark.parametrize("anchor", ["centroid", "nose_bridge"])
def test_facing_puts_the_anchor_on_the_optical_axis_at_the_standoff(anchor):
    """The facing pose is the rotation diag(-1, 1, -1) and the translation that puts the anchor
    (the body origin, or the nose bridge) at (0, 0, standoff); the points are the shape there."""
    from f2f_track.geometry.body import facing_pose_and_points
    from f2f_track.keypoints import NOSE_BRIDGE

    S = _shape_in_its_body_frame()
    T, P_cam = facing_pose_and_points(S, 0.8, anchor)
    np.testing.assert_array_equal(T[:3, :3], FACING_ROTATION)
    np.testing.assert_array_equal(T[3], [0, 0, 0, 1])
    np.testing.assert_allclose(P_cam, transform_points(T, S), atol=1e-15)
    anchor_cam = P_cam[NOSE_BRIDGE] if anchor == "nose_bridge" else transform_points(T, np.zeros((1, 3)))[0]
    np.testing.assert_allclose(anchor_cam, [0, 0, 0.8], atol=1e-15)
    np.testing.assert_array_equal(facing_body2cam(S, 0.8, anchor), T)
    if anchor == "centroid":
        np.testing.assert_array_equal(facing_body2cam(S, 0.8), T)  # the default anchor
        np.testing.assert_array_equal(facing_pose_and_points(S, 0.8)[0], T)


def test_the_nose_bridge_anchor_moves_the_body_by_its_nose():
    S = _shape_in_its_body_frame()
    a, b = facing_body2cam(S, 2.0), facing_body2cam(S, 2.0, "nose_bridge")
    np.testing.assert_allclose(b[:3, 3] - a[:3, 3], -FACING_ROTATION @ S[0], atol=1e-15)
    assert np.linalg.norm(S[0]) > 0.2


@pytest.mark.parametrize("standoff", [0.0, -1.0, np.inf, np.nan])
def test_a_standoff_must_be_a_positive_finite_distance(standoff):
    from f2f_track.geometry.body import check_standoff

    with pytest.raises(ValueError, match="positive distance"):
        check_standoff(standoff)
    assert check_standoff(0.5) == 0.5 and isinstance(check_standoff(np.float32(2)), float)


def test_an_unknown_anchor_is_refused():
    with pytest.raises(ValueError, match="anchor must be"):
        facing_body2cam(_shape_in_its_body_frame(), 2.0, "NOSE_BRIDGE")


def test_the_cross_product_is_numpys():
    from f2f_track.geometry.body import cross

    rng = np.random.default_rng(3)
    a, b = rng.normal(size=3), rng.normal(size=3)
    np.testing.assert_allclose(cross(a, b), np.cross(a, b), atol=1e-15)
    assert cross(a, b).shape == (3,)
