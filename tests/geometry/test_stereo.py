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
