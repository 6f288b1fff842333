"""Triangulation of keypoints in raw pixels into the left camera frame.

Reference: cv2.triangulatePoints on undistorted normalised points with P_L = [I | 0],
P_R = [R | T] (no rectification involved).
"""

import cv2
import numpy as np
import pytest

from f2f_track import KeypointError, PointStatus, triangulate
from f2f_track.anthropometry import mean_shape
from f2f_track.geometry.body import transform_points
from f2f_track.geometry.stereo import MAX_EPIPOLAR_RAD
from f2f_track.sim.frames import add_pixel_noise, project_stereo
from f2f_track.sim.poses import CANONICAL_POSES, canonical_body2cam


def _opencv_reference(rig, left, right):
    xl = rig.left.undistort(left[:, :2])
    xr = rig.right.undistort(right[:, :2])
    X = cv2.triangulatePoints(np.eye(3, 4), np.column_stack([rig.R, rig.T]), xl.T, xr.T)
    return (X[:3] / X[3]).T


@pytest.mark.parametrize("pose", CANONICAL_POSES)
@pytest.mark.parametrize("distance_m", [1.0, 2.0, 3.0])
def test_noise_free_triangulation_is_exact(strong_rig, pose, distance_m):
    P = transform_points(canonical_body2cam(pose, distance_m), mean_shape())
    pts = triangulate(strong_rig, *project_stereo(strong_rig, P))
    assert pts.valid.all()
    assert np.abs(pts.P_cam - P).max() < 1e-6
    np.testing.assert_allclose(pts.epipolar_px, 0, atol=1e-6)


@pytest.mark.parametrize("rig_name", ["strong_rig", "paper_rig", "fisheye_rig"])
def test_agrees_with_opencv_triangulate_points(rig_name, request, rng):
    rig = request.getfixturevalue(rig_name)
    P = np.column_stack([rng.uniform(-0.4, 0.4, (6, 2)), rng.uniform(1.0, 3.0, 6)])
    left, right = project_stereo(rig, P)
    np.testing.assert_allclose(triangulate(rig, left, right).P_cam, _opencv_reference(rig, left, right), atol=1e-9)
    # with 0.5 px noise the two estimators differ far less than either differs from the truth
    nl, nr = add_pixel_noise(left, rng, 0.5), add_pixel_noise(right, rng, 0.5)
    ours, ref = triangulate(rig, nl, nr, max_epipolar_px=1e3).P_cam, _opencv_reference(rig, nl, nr)
    assert np.linalg.norm(ours - ref, axis=1).max() < 0.2 * np.linalg.norm(ref - P, axis=1).max()


def _frame(rig):
    P = transform_points(canonical_body2cam("upright_facing", 2.0), mean_shape())
    return project_stereo(rig, P)


def test_status_reasons(paper_rig):
    left, right = _frame(paper_rig)
    left[0] = np.nan  # missing
    right[1, 2] = 0.01  # below pcutoff
    left[2, 0] = 700.0  # outside the 640 px image
    right[3, 0] = left[3, 0] + 5.0  # right of the left view: negative disparity
    right[4, 1] += 60.0  # epipolar violation
    pts = triangulate(paper_rig, left, right, max_epipolar_px=40.0)
    assert pts.status.tolist() == [
        PointStatus.MISSING, PointStatus.BELOW_PCUTOFF, PointStatus.OUTSIDE_IMAGE,
        PointStatus.NON_POSITIVE_DISPARITY, PointStatus.EPIPOLAR, PointStatus.OK,
    ]  # fmt: skip
    assert np.isnan(pts.P_cam[:5]).all() and np.isfinite(pts.P_cam[5]).all()
    assert pts.left_ok.tolist() == [False, True, False, True, True, True]
    assert pts.right_ok.tolist() == [True, False, True, True, True, True]
    assert pts.reasons()[0] == "nose_bridge: MISSING"


def test_depth_range(paper_rig):
    P = transform_points(canonical_body2cam("upright_facing", 2.0), mean_shape())
    left, right = project_stereo(paper_rig, P)
    pts = triangulate(paper_rig, left, right, depth_range_m=(0.2, 1.9))
    assert set(pts.status[P[:, 2] > 1.9]) == {PointStatus.DEPTH_RANGE}
    assert (pts.status[P[:, 2] <= 1.9] == PointStatus.OK).all()


def test_inputs_are_not_modified(paper_rig):
    left, right = _frame(paper_rig)
    left[0] = np.nan
    before = left.copy()
    triangulate(paper_rig, left, right)
    np.testing.assert_array_equal(left, before)


def test_bad_arrays_raise_with_index(paper_rig):
    left, right = _frame(paper_rig)
    right[5, 0] = -np.inf
    with pytest.raises(KeypointError, match=r"right\[5, 0\]"):
        triangulate(paper_rig, left, right)
    with pytest.raises(KeypointError, match=r"left: expected shape"):
        triangulate(paper_rig, left[:5], right)


def _rig_strategy():
    """Valid rigs: focal lengths, principal points, distortion, baselines and a right camera
    turned and offset a little, as real calibrations are."""
    from hypothesis import strategies as st

    from f2f_track import Camera, StereoRig
    from f2f_track.geometry.se3 import so3_exp

    def build(f, dcx, dcy, k1, k2, p1, p2, baseline, rot, ty, tz, df):
        w, h = 1280, 960
        cams = []
        for g in (f, f * (1 + df)):
            K = np.array([[g, 0, w / 2 + dcx], [0, g, h / 2 + dcy], [0, 0, 1.0]])
            cams.append(Camera(K, np.array([k1, k2, p1, p2, 0.0]), (w, h)))
        return StereoRig(cams[0], cams[1], so3_exp(np.radians(rot)), np.array([-baseline, ty * baseline, tz * baseline]))

    small = st.floats(-1.0, 1.0)
    return st.builds(build, st.floats(400.0, 1400.0), st.floats(-30, 30), st.floats(-30, 30), st.floats(-0.3, 0.05),
                     st.floats(-0.02, 0.08), st.floats(-1e-3, 1e-3), st.floats(-1e-3, 1e-3), st.floats(0.06, 0.5),
                     st.tuples(small, small, small), st.floats(-0.05, 0.05), st.floats(-0.05, 0.05),
                     st.floats(-0.02, 0.02))  # fmt: skip


def _raw_from_rectified(rig, view: str, uv_rect):
    """Raw pixels of rectified pixels (N, 2) of one view: the ray through the rectified camera,
    turned back into the view's own frame and projected through its lens."""
    rect = rig.rectification
    R, P, cam = (rect.R1, rect.P1, rig.left) if view == "left" else (rect.R2, rect.P2, rig.right)
    rays = np.column_stack([uv_rect, np.ones(len(uv_rect))]) @ np.linalg.inv(P[:, :3]).T
    return cam.project(rays @ R)  # R^T ray, row-wise


def test_projected_points_triangulate_back_for_any_rig_and_any_vertical_disagreement_within_the_gate():
    """For any valid rig, points projected into both views and pulled apart vertically by up to
    the epipolar gate (half up in one view, half down in the other) triangulate back to
    themselves: the vertical coordinate is the two views' mean. Pulled by the full amount in one
    view only, the point moves by half of it; beyond the gate, it is refused."""
    from hypothesis import HealthCheck, given, settings
    from hypothesis import strategies as st

    @settings(max_examples=60, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
    @given(_rig_strategy(), st.floats(-1.0, 1.0), st.integers(0, 10_000))
    def check(rig, fraction, seed):
        rng = np.random.default_rng(seed)
        rect = rig.rectification
        gate = MAX_EPIPOLAR_RAD * rect.f_px
        Z = rng.uniform(1.5, 6.0, 6)
        uv = rng.uniform([0.35, 0.35], [0.65, 0.65], (6, 2)) * rig.size  # well inside both images
        X_rect = np.column_stack([(uv - rect.P1[:2, 2]) * Z[:, None] / rect.f_px, Z])
        P_cam = X_rect @ rect.R1  # the points, left optical frame
        uvL = X_rect[:, :2] / Z[:, None] * rect.f_px + rect.P1[:2, 2]
        uvR = uvL - np.column_stack([rect.f_px * rect.baseline_m / Z, np.zeros(6)])
        d = 0.95 * fraction * gate
        left = np.column_stack([_raw_from_rectified(rig, "left", uvL + [0.0, d / 2]), np.ones(6)])
        right = np.column_stack([_raw_from_rectified(rig, "right", uvR - [0.0, d / 2]), np.ones(6)])
        pts = triangulate(rig, left, right)
        assert pts.valid.all()
        np.testing.assert_allclose(pts.P_cam, P_cam, atol=1e-6 * Z.max(), rtol=1e-7)
        np.testing.assert_allclose(pts.epipolar_px, d, atol=1e-6)
        exact_left = np.column_stack([_raw_from_rectified(rig, "left", uvL), np.ones(6)])
        one_view = np.column_stack([_raw_from_rectified(rig, "right", uvR - [0.0, d]), np.ones(6)])
        moved = triangulate(rig, exact_left, one_view)
        expected_y = X_rect[:, 1] - 0.5 * d * Z / rect.f_px  # half the disagreement, at the point's depth
        np.testing.assert_allclose((moved.P_cam @ rect.R1.T)[:, 1], expected_y, atol=1e-6 * Z.max())
        beyond = np.column_stack([_raw_from_rectified(rig, "right", uvR - [0.0, 1.05 * gate]), np.ones(6)])
        assert (triangulate(rig, exact_left, beyond).status == int(PointStatus.EPIPOLAR)).all()

    check()


def test_a_likelihood_at_the_cutoff_counts_as_detected(paper_rig):
    from f2f_track.geometry.stereo import triangulate_checked

    left, right = _frame(paper_rig)
    left[:, 2], right[:, 2] = 0.05, 0.5
    assert triangulate(paper_rig, left, right).valid.all()  # the paper's cut-off, kept at equality
    assert triangulate_checked(paper_rig, left, right).valid.all()  # the same default
    left[0, 2] = 0.0499
    assert triangulate_checked(paper_rig, left, right).status[0] == PointStatus.BELOW_PCUTOFF


def test_the_epipolar_gate_given_is_the_one_applied(paper_rig):
    left, right = _frame(paper_rig)
    right[2, 1] += 5.0
    assert triangulate(paper_rig, left, right).status[2] == PointStatus.OK  # within the default 40 px
    assert triangulate(paper_rig, left, right, max_epipolar_px=3.0).status[2] == PointStatus.EPIPOLAR


def _rectified_pair(rig, uv_left_rect, disparity_px):
    uvL = np.atleast_2d(uv_left_rect).astype(float)
    uvR = uvL - np.column_stack([np.atleast_1d(disparity_px), np.zeros(len(uvL))])
    det = lambda view, uv: np.column_stack([_raw_from_rectified(rig, view, uv), np.ones(len(uv))])  # noqa: E731
    return det("left", uvL), det("right", uvR)


def test_zero_disparity_is_at_infinity_and_a_small_one_is_far_away(paper_rig):
    """Rectified u_L - u_R = 0 is a point at infinity (refused); 0.5 px is a point f b / 0.5
    away, triangulated where the depth range allows it."""
    rect = paper_rig.rectification
    centre = rect.P1[:2, 2] + (10.0, -20.0)
    left, right = _rectified_pair(paper_rig, np.tile(centre, (6, 1)), [0.0, 0.5, 0.5, 4.0, 4.0, 4.0])
    pts = triangulate(paper_rig, left, right, depth_range_m=(0.2, 1e3))
    assert pts.status[0] == PointStatus.NON_POSITIVE_DISPARITY and pts.valid[1:].all()
    np.testing.assert_allclose(pts.disparity_px, [0.0, 0.5, 0.5, 4.0, 4.0, 4.0], atol=1e-6)
    Z_rect = (pts.P_cam @ rect.R1.T)[1, 2]  # depth along the rectified axis
    assert Z_rect == pytest.approx(rect.f_px * rect.baseline_m / 0.5, rel=1e-9)


def test_a_point_beyond_the_depth_range_has_no_coordinates(paper_rig):
    rect = paper_rig.rectification
    uv = np.tile(rect.P1[:2, 2], (6, 1))
    uv[1, 0] = 600.0  # the near point's right view is far to the left
    disparity = rect.f_px * rect.baseline_m / np.array([40.0, 0.15, 2.0, 2.0, 2.0, 2.0])  # rectified depths
    left, right = _rectified_pair(paper_rig, uv, disparity)
    pts = triangulate(paper_rig, left, right)
    assert pts.status[:2].tolist() == [PointStatus.DEPTH_RANGE] * 2 and pts.valid[2:].all()
    assert np.isnan(pts.P_cam[:2]).all() and np.isfinite(pts.P_cam[2:]).all()


def test_the_rectified_pixels_are_the_rigs_rectified_projection(strong_rig, rng):
    """uv_rect_left/right are the rectified cameras' projections of the point (P1 R1 X, P2 R2
    (R X + T)); disparity and epipolar difference are theirs."""
    rect = strong_rig.rectification
    P = np.column_stack([rng.uniform(-0.4, 0.4, (6, 2)), rng.uniform(1.0, 3.0, 6)])
    pts = triangulate(strong_rig, *project_stereo(strong_rig, P))

    def project(Pm, Rr, M):
        X = Pm @ Rr.T
        h = np.column_stack([X, np.ones(len(X))]) @ M.T
        return h[:, :2] / h[:, 2:]

    uvL = project(P, rect.R1, rect.P1)
    uvR = project(P @ strong_rig.R.T + strong_rig.T, rect.R2, rect.P2 - np.c_[np.zeros((3, 3)), rect.P2[:, 3]])
    np.testing.assert_allclose(pts.uv_rect_left, uvL, atol=1e-6)
    np.testing.assert_allclose(pts.uv_rect_right, uvR, atol=1e-6)
    np.testing.assert_allclose(pts.disparity_px, uvL[:, 0] - uvR[:, 0], atol=1e-6)
    np.testing.assert_allclose(pts.epipolar_px, uvL[:, 1] - uvR[:, 1], atol=1e-6)
